// Writes the brushes the project ships for --brush-dir (bench/brushes/): three grey pairs drawn after
// real tools -- a flat bristle brush, a round brush and a palette knife -- as NAME_alpha.png +
// NAME_height.png, and one RGBA texture (dab.png) for the impressionist style's textured strokes. They
// follow the brush atlas's layout (src/paint/brushes.hpp): the stroke runs along x, the first and last
// quarter are its start and end caps, the middle half is stretched along the stroke.
//   impasto_make_brushes OUT_DIR              the brushes, the same bytes on every run
//   impasto_make_brushes --sheet OUT.png LABEL=IMAGE ...   swatches side by side in one labelled sheet
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "io/image_io.hpp"

using namespace impasto;

namespace {

constexpr float kPi = 3.14159265f;

uint64_t mix(uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

// A value in [0, 1) per lattice point, and smooth value noise from them.
float lattice(uint64_t seed, int64_t i, int64_t j) {
    return float(mix(seed ^ mix(uint64_t(i) * 0x632BE59BD9B4E019ull + uint64_t(j))) >> 40) / float(1 << 24);
}
float noise(uint64_t seed, float x, float y) {
    const float fx = std::floor(x), fy = std::floor(y);
    const auto s = [](float t) { return t * t * (3.f - 2.f * t); };
    const float tx = s(x - fx), ty = s(y - fy);
    const auto ix = int64_t(fx), iy = int64_t(fy);
    const float a = lattice(seed, ix, iy) + (lattice(seed, ix + 1, iy) - lattice(seed, ix, iy)) * tx;
    const float b = lattice(seed, ix, iy + 1) + (lattice(seed, ix + 1, iy + 1) - lattice(seed, ix, iy + 1)) * tx;
    return a + (b - a) * ty;
}
float smoothstep(float e0, float e1, float x) {
    const float t = std::clamp((x - e0) / (e1 - e0), 0.f, 1.f);
    return t * t * (3.f - 2.f * t);
}

struct Brush {
    cv::Mat alpha, height;  // CV_32F in [0, 1]
};

// Position in brush space: u along [0, 1), a across [-1, 1], s into a cap (0 at the body, 1 at the tip).
struct Point {
    float u, a, s;
    bool start;
};
Point at(int x, int y, int w, int h) {
    const float u = (x + 0.5f) / w, a = ((y + 0.5f) / h - 0.5f) * 2.f;
    float s = -1.f;
    if (u < 0.25f) s = (0.25f - u) / 0.25f;
    if (u > 0.75f) s = (u - 0.75f) / 0.25f;
    return {u, a, s, u < 0.5f};
}
float superellipse(const Point& p, float e) {
    if (p.s <= 0.f) return std::abs(p.a);
    return std::pow(std::pow(p.s, e) + std::pow(std::abs(p.a), e), 1.f / e);
}

Brush flatBristle(int w, int h) {
    Brush b{cv::Mat(h, w, CV_32F), cv::Mat(h, w, CV_32F)};
    const int bristles = 26;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const Point p = at(x, y, w, h);
            const float q = (p.a + 1.f) * 0.5f * bristles;
            const int k = int(std::floor(q));
            // Each bristle ends at its own length: ragged, square tips.
            const float tip = 0.55f + 0.4f * lattice(11, k, p.start ? 1 : 2);
            const float d = superellipse({p.u, p.a, p.s / tip, p.start}, 6.f);
            float alpha = 1.f - smoothstep(0.86f, 0.98f, d);
            alpha *= 1.f - 0.6f * smoothstep(0.7f, 0.95f, noise(13, q * 2.f, p.u * 6.f)) * smoothstep(0.7f, 1.f, d);
            b.alpha.at<float>(y, x) = std::clamp(alpha, 0.f, 1.f);
            // Grooves between bristles, deeper where a bristle carried less paint; the load thins along
            // the stroke.
            const float groove = 0.5f - 0.5f * std::cos(2.f * kPi * (q - k));
            const float load = 0.6f + 0.4f * noise(17, p.u * 4.f + k * 3.1f, 0.f);
            float height = 0.55f * groove * load + 0.2f * (1.f - p.u) + 0.1f * noise(19, p.u * 90.f, q * 3.f);
            height += 0.25f * std::exp(-std::pow((d - 0.86f) / 0.06f, 2.f));  // paint pushed up at the sides
            b.height.at<float>(y, x) = height;
        }
    return b;
}

Brush round(int w, int h) {
    Brush b{cv::Mat(h, w, CV_32F), cv::Mat(h, w, CV_32F)};
    const int bristles = 12;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const Point p = at(x, y, w, h);
            // The body tapers a little towards the end, as a round brush lifting off.
            const float taper = 1.f - 0.12f * smoothstep(0.4f, 0.75f, p.u);
            const Point t{p.u, p.a / taper, p.s, p.start};
            const float d = superellipse(t, 2.f);
            const float edge = 0.9f + 0.06f * noise(23, p.u * 30.f, p.a > 0 ? 1.f : 5.f);
            b.alpha.at<float>(y, x) = 1.f - smoothstep(edge - 0.14f, edge, d);
            const float q = (t.a + 1.f) * 0.5f * bristles;
            const float groove = 0.5f - 0.5f * std::cos(2.f * kPi * q);
            b.height.at<float>(y, x) = 0.6f * (1.f - std::min(d * d, 1.f)) + 0.18f * groove * (0.7f + 0.3f * noise(29, p.u * 5.f, q)) +
                                       0.06f * noise(31, p.u * 120.f, q * 4.f);
        }
    return b;
}

Brush paletteKnife(int w, int h) {
    Brush b{cv::Mat(h, w, CV_32F), cv::Mat(h, w, CV_32F)};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const Point p = at(x, y, w, h);
            // A square start where the blade set down, a long lifted end.
            const float d = p.start ? superellipse(p, 8.f) : superellipse({p.u, p.a, p.s, false}, 3.f);
            const float edge = 0.97f;
            b.alpha.at<float>(y, x) = 1.f - smoothstep(edge - 0.05f, edge, d);
            // A smooth slab, thicker on one side, with ridges squeezed out at both edges and a few scrapes.
            float height = 0.25f + 0.15f * p.a + 0.6f * std::exp(-std::pow((d - 0.88f) / 0.05f, 2.f));
            for (int i = 0; i < 3; ++i) {
                const float line = -0.5f + 0.5f * i + 0.2f * (lattice(37, i, 0) - 0.5f);
                height -= 0.2f * std::exp(-std::pow((p.a - line) / 0.02f, 2.f)) * (0.5f + 0.5f * noise(41, p.u * 3.f, float(i)));
            }
            height += 0.03f * noise(43, p.u * 200.f, p.a * 30.f);
            b.height.at<float>(y, x) = height;
        }
    return b;
}

// Heights stretched over the bytes where the brush is opaque, so every brush's relief means the same.
cv::Mat heightBytes(const Brush& b) {
    double lo = 1e9, hi = -1e9;
    for (int y = 0; y < b.height.rows; ++y)
        for (int x = 0; x < b.height.cols; ++x)
            if (b.alpha.at<float>(y, x) > 0.f) {
                lo = std::min(lo, double(b.height.at<float>(y, x)));
                hi = std::max(hi, double(b.height.at<float>(y, x)));
            }
    cv::Mat out;
    b.height.convertTo(out, CV_8U, 224.0 / (hi - lo), 16.0 - lo * 224.0 / (hi - lo));
    return out;
}

void writePair(const std::string& dir, const std::string& name, const Brush& b) {
    cv::Mat alpha;
    b.alpha.convertTo(alpha, CV_8U, 255.0);
    writeImageAtomic(dir + "/" + name + "_alpha.png", alpha);
    writeImageAtomic(dir + "/" + name + "_height.png", heightBytes(b));
}

// A round dab whose colour varies along the bristles: warm and cool streaks around white, so the
// stroke colour shows through with a painter's broken colour (Litwinowicz 1997 Color Plates 7-8).
void writeDab(const std::string& dir, int w, int h) {
    const Brush r = round(w, h);
    cv::Mat rgba(h, w, CV_8UC4);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const Point p = at(x, y, w, h);
            const float streak = noise(47, p.u * 3.f, (p.a + 1.f) * 9.f) - 0.5f;
            const float shade = 0.85f + 0.15f * r.height.at<float>(y, x);
            const float rgb[3] = {shade * (1.f + 0.25f * streak), shade, shade * (1.f - 0.25f * streak)};
            auto* px = rgba.ptr<uint8_t>(y) + 4 * x;
            for (int c = 0; c < 3; ++c) px[c] = uint8_t(std::lround(255.f * std::clamp(rgb[c], 0.f, 1.f)));
            px[3] = uint8_t(std::lround(255.f * r.alpha.at<float>(y, x)));
        }
    writeImageAtomic(dir + "/dab.png", rgba);
}

int sheet(const std::string& out, int count, char** items) {
    std::vector<cv::Mat> rows;
    for (int i = 0; i < count; ++i) {
        const std::string item = items[i];
        const size_t eq = item.find('=');
        if (eq == std::string::npos) throw std::runtime_error("expected LABEL=IMAGE, got '" + item + "'");
        cv::Mat img = readImageRgb8(item.substr(eq + 1));
        cv::Mat row(img.rows + 28, std::max(img.cols, 160), CV_8UC3, cv::Scalar(255, 255, 255));
        img.copyTo(row(cv::Rect(0, 28, img.cols, img.rows)));
        cv::putText(row, item.substr(0, eq), {6, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
        rows.push_back(row);
    }
    // Side by side, the shorter padded with white below.
    int height = 0;
    for (const cv::Mat& r : rows) height = std::max(height, r.rows);
    for (cv::Mat& r : rows) {
        if (r.rows < height) cv::copyMakeBorder(r, r, 0, height - r.rows, 0, 0, cv::BORDER_CONSTANT, cv::Scalar(255, 255, 255));
        cv::copyMakeBorder(r, r, 0, 0, 0, 4, cv::BORDER_CONSTANT, cv::Scalar(255, 255, 255));
    }
    cv::Mat all;
    cv::hconcat(rows, all);
    writeImageAtomic(out, all);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        if (argc >= 4 && std::string(argv[1]) == "--sheet") return sheet(argv[2], argc - 3, argv + 3);
        if (argc != 2) {
            std::fprintf(stderr, "usage: %s OUT_DIR | --sheet OUT.png LABEL=IMAGE ...\n", argv[0]);
            return 2;
        }
        const std::string dir = argv[1];
        writePair(dir, "flat", flatBristle(512, 128));
        writePair(dir, "round", round(384, 96));
        writePair(dir, "knife", paletteKnife(512, 128));
        writeDab(dir, 256, 64);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "make_brushes: %s\n", e.what());
        return 1;
    }
    return 0;
}
