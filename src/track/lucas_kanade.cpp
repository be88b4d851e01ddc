#include "track/lucas_kanade.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"

namespace impasto {
namespace {

// The window side rounded up to whole AVX2 vectors of floats.
int laneWidth(int window) { return (window + 7) / 8 * 8; }

// Fills the `border` pixels round the padded image's centre by reflecting it (OpenCV's
// BORDER_REFLECT_101: ... 2 1 | 0 1 2 ...), or with zeros.
void fillBorder(cv::Mat& padded, int border, bool reflect) {
    const int rows = padded.rows - 2 * border, cols = padded.cols - 2 * border;
    auto reflected = [](int i, int n) {
        if (n == 1) return 0;
        while (i < 0 || i >= n) i = i < 0 ? -i : 2 * (n - 1) - i;
        return i;
    };
    for (int y = border; y < border + rows; ++y) {
        float* row = padded.ptr<float>(y);
        for (int x = 0; x < border; ++x) {
            row[x] = reflect ? row[border + reflected(x - border, cols)] : 0.f;
            const int right = border + cols + x;
            row[right] = reflect ? row[border + reflected(cols + x, cols)] : 0.f;
        }
    }
    const size_t bytes = size_t(padded.cols) * sizeof(float);
    for (int y = 0; y < border; ++y) {
        float* top = padded.ptr<float>(y);
        float* bottom = padded.ptr<float>(border + rows + y);
        if (reflect) {
            std::memcpy(top, padded.ptr<float>(border + reflected(y - border, rows)), bytes);
            std::memcpy(bottom, padded.ptr<float>(border + reflected(rows + y, rows)), bytes);
        } else {
            std::memset(top, 0, bytes);
            std::memset(bottom, 0, bytes);
        }
    }
}

void fillLevel(const cv::Mat& grey8, int border, LkLevel& level) {
    level.size = grey8.size();
    const cv::Size padded(grey8.cols + 2 * border, grey8.rows + 2 * border);
    const cv::Rect inner(border, border, grey8.cols, grey8.rows);
    level.image.create(padded, CV_32F);
    level.dx.create(padded, CV_32F);
    level.dy.create(padded, CV_32F);
    cv::Mat image = level.image(inner), dx = level.dx(inner), dy = level.dy(inner);
    grey8.convertTo(image, CV_32F);
    fillBorder(level.image, border, true);
    // Scharr's kernel sums to 32 times the gradient; scaled back to grey levels per pixel.
    cv::Scharr(grey8, dx, CV_32F, 1, 0, 1.0 / 32.0, 0.0, cv::BORDER_REFLECT_101);
    cv::Scharr(grey8, dy, CV_32F, 0, 1, 1.0 / 32.0, 0.0, cv::BORDER_REFLECT_101);
    fillBorder(level.dx, border, false);
    fillBorder(level.dy, border, false);
}

struct Bilinear {
    int x = 0, y = 0;  // top-left sample, in padded coordinates
    float w00 = 0, w01 = 0, w10 = 0, w11 = 0;
};

// The window's top-left corner `p` (level coordinates); false when OpenCV would call it out of the image.
bool locate(cv::Point2f p, const cv::Size& size, int window, int border, Bilinear& b) {
    const int ix = int(std::floor(p.x)), iy = int(std::floor(p.y));
    if (ix < -window || ix >= size.width || iy < -window || iy >= size.height) return false;
    const float a = p.x - float(ix), c = p.y - float(iy);
    b.x = ix + border;
    b.y = iy + border;
    b.w00 = (1.f - a) * (1.f - c);
    b.w01 = a * (1.f - c);
    b.w10 = (1.f - a) * c;
    b.w11 = a * c;
    return true;
}

// Samples `window` rows of `stride` columns of `m` at `b` into `out`.
[[gnu::target_clones("avx2", "default")]] void sampleWindow(const cv::Mat& m, const Bilinear& b, int window, int stride,
                                                            float* out) {
    for (int y = 0; y < window; ++y) {
        const float* r0 = m.ptr<float>(b.y + y) + b.x;
        const float* r1 = m.ptr<float>(b.y + y + 1) + b.x;
        float* o = out + y * stride;
        for (int x = 0; x < stride; ++x) o[x] = b.w00 * r0[x] + b.w01 * r0[x + 1] + b.w10 * r1[x] + b.w11 * r1[x + 1];
    }
}

// The window's mismatch with J at `j` weighted by the gradient: b = sum (J - I) grad I. Eight lanes of
// partial sums, so the loop vectorises whole (AVX2 or two SSE registers) with no reduction inside.
[[gnu::target_clones("avx2", "default")]] void mismatch(const float* __restrict r0, size_t rowStep, const Bilinear& j,
                                                        const float* __restrict I, const float* __restrict Ix,
                                                        const float* __restrict Iy, int rows, int stride, float& b1,
                                                        float& b2) {
    float s1[8] = {}, s2[8] = {};
    const float w00 = j.w00, w01 = j.w01, w10 = j.w10, w11 = j.w11;
    for (int y = 0; y < rows; ++y, r0 += rowStep) {
        const float* __restrict r1 = r0 + rowStep;
        const float* __restrict t = I + y * stride;
        const float* __restrict gx = Ix + y * stride;
        const float* __restrict gy = Iy + y * stride;
        for (int x = 0; x < stride; x += 8)
            for (int l = 0; l < 8; ++l) {
                const int k = x + l;
                const float d = w00 * r0[k] + w01 * r0[k + 1] + w10 * r1[k] + w11 * r1[k + 1] - t[k];
                s1[l] += d * gx[k];
                s2[l] += d * gy[k];
            }
    }
    for (int l = 0; l < 8; ++l) {
        b1 += s1[l];
        b2 += s2[l];
    }
}

struct Tracker {
    const LkPyramid& prev;
    const LkPyramid& next;
    const std::vector<cv::Point2f>& from;
    std::vector<cv::Point2f>& to;
    std::vector<uint8_t>& status;
    const LkParams& p;
    int maxLevel;

    void operator()(const cv::Range& range) const;
};

// The points of `range`; compiled for AVX2 too (the window loops are 8 floats wide there), chosen at run time.
[[gnu::target_clones("avx2", "default")]] void trackRange(const Tracker& t, int begin, int end) {
    const LkParams& p = t.p;
    const LkPyramid& prev = t.prev;
    const LkPyramid& next = t.next;
    const std::vector<cv::Point2f>& from = t.from;
    std::vector<cv::Point2f>& to = t.to;
    std::vector<uint8_t>& status = t.status;
    const int maxLevel = t.maxLevel;
    const cv::Range range(begin, end);

    // The window's rows are held `stride` wide, a whole number of vector lanes: the columns past the
    // window carry zero gradient, so they add nothing to any sum and the loops need no remainder.
    const int win = p.window, stride = laneWidth(win), area = win * win, held = win * stride;
    const float half = float(win - 1) / 2.f;
    std::vector<float> buffer(size_t(held) * 3);
    float* I = buffer.data();
    float* Ix = I + held;
    float* Iy = Ix + held;
    const float epsilonSq = float(p.epsilon * p.epsilon);
    // OpenCV's threshold is on its scaled tensor (see LkParams::minEigThreshold): 1024 times smaller.
    const float minEig = float(p.minEigThreshold) * 1024.f * float(area);
    const float minDeterminant = FLT_EPSILON * 1024.f * 1024.f;
    for (int i = range.start; i < range.end; ++i) {
        status[size_t(i)] = 1;
        cv::Point2f nextPt;
        for (int level = maxLevel; level >= 0; --level) {
            const LkLevel& L = prev.levels[size_t(level)];
            const LkLevel& J = next.levels[size_t(level)];
            const float scale = 1.f / float(1 << level);
            const cv::Point2f prevPt = from[size_t(i)] * scale - cv::Point2f(half, half);
            if (level == maxLevel) nextPt = p.useInitialFlow ? to[size_t(i)] * scale : from[size_t(i)] * scale;
            else nextPt *= 2.f;
            Bilinear at;
            if (!locate(prevPt, L.size, win, prev.border, at)) {
                if (level == 0) status[size_t(i)] = 0;
                continue;
            }
            sampleWindow(L.image, at, win, stride, I);
            sampleWindow(L.dx, at, win, stride, Ix);
            sampleWindow(L.dy, at, win, stride, Iy);
            for (int y = 0; y < win; ++y)
                for (int x = win; x < stride; ++x) Ix[y * stride + x] = Iy[y * stride + x] = 0.f;
            float a11 = 0, a12 = 0, a22 = 0;
            {
                float s11[8] = {}, s12[8] = {}, s22[8] = {};
                // held is whole lanes of eight (laneWidth).
                for (int k = 0; k < held; k += 8)
                    for (int l = 0; l < 8; ++l) {
                        s11[l] += Ix[k + l] * Ix[k + l];
                        s12[l] += Ix[k + l] * Iy[k + l];
                        s22[l] += Iy[k + l] * Iy[k + l];
                    }
                for (int l = 0; l < 8; ++l) {
                    a11 += s11[l];
                    a12 += s12[l];
                    a22 += s22[l];
                }
            }
            const float det = a11 * a22 - a12 * a12;
            const float smaller = (a22 + a11 - std::sqrt((a11 - a22) * (a11 - a22) + 4.f * a12 * a12)) / 2.f;
            if (smaller < minEig || det < minDeterminant) {
                if (level == 0) status[size_t(i)] = 0;
                continue;
            }
            const float inv = 1.f / det;
            cv::Point2f previousStep(0.f, 0.f);
            cv::Point2f corner = nextPt - cv::Point2f(half, half);
            for (int iteration = 0; iteration < p.maxIterations; ++iteration) {
                Bilinear j;
                if (!locate(corner, J.size, win, next.border, j)) {
                    if (level == 0) status[size_t(i)] = 0;
                    break;
                }
                float b1 = 0, b2 = 0;
                mismatch(J.image.ptr<float>(j.y) + j.x, J.image.step1(), j, I, Ix, Iy, win, stride, b1, b2);
                const cv::Point2f step((a12 * b2 - a22 * b1) * inv, (a12 * b1 - a11 * b2) * inv);
                corner += step;
                nextPt = corner + cv::Point2f(half, half);
                if (step.dot(step) <= epsilonSq) break;
                // Stepping back and forth across the answer: it lies halfway.
                if (iteration > 0 && std::abs(step.x + previousStep.x) < 0.01f &&
                    std::abs(step.y + previousStep.y) < 0.01f) {
                    nextPt -= step * 0.5f;
                    break;
                }
                previousStep = step;
            }
        }
        to[size_t(i)] = nextPt;
    }
}

void Tracker::operator()(const cv::Range& range) const { trackRange(*this, range.start, range.end); }

}  // namespace

void buildLkPyramid(const cv::Mat& grey8, int window, int maxLevel, LkPyramid& out) {
    if (grey8.empty() || grey8.type() != CV_8UC1) throw Error("buildLkPyramid: expected a non-empty 8-bit grey image");
    if (window < 3 || maxLevel < 0) throw Error("buildLkPyramid: window must be at least 3 and maxLevel not negative");
    // A window's rows are read laneWidth wide, plus one column for the bilinear weights.
    out.border = laneWidth(window) + 1;
    // The 8-bit levels each next one is reduced from, as OpenCV reduces them (pyrDown rounds to 8 bits).
    std::vector<cv::Mat> grey{grey8};
    cv::Size size = grey8.size();
    for (int level = 1; level <= maxLevel; ++level) {
        size = cv::Size((size.width + 1) / 2, (size.height + 1) / 2);
        if (size.width <= window || size.height <= window) break;
        cv::Mat reduced;
        cv::pyrDown(grey.back(), reduced, size);
        grey.push_back(reduced);
    }
    out.levels.resize(grey.size());
    for (size_t level = 0; level < grey.size(); ++level) fillLevel(grey[level], out.border, out.levels[level]);
}

void trackLucasKanade(const LkPyramid& prev, const LkPyramid& next, const std::vector<cv::Point2f>& from,
                      std::vector<cv::Point2f>& to, std::vector<uint8_t>& status, const LkParams& params) {
    if (params.window < 3 || params.maxLevel < 0 || params.maxIterations < 1)
        throw Error("trackLucasKanade: window must be at least 3, maxLevel not negative, maxIterations positive");
    const int border = laneWidth(params.window) + 1;
    if (prev.levels.empty() || next.levels.empty() || prev.border < border || next.border < border)
        throw Error("trackLucasKanade: the pyramids are empty or were built for a smaller window");
    if (params.useInitialFlow && to.size() != from.size())
        throw Error("trackLucasKanade: an initial guess needs one position per point");
    to.resize(from.size());
    status.assign(from.size(), 0);
    const int maxLevel = std::min({params.maxLevel, int(prev.levels.size()) - 1, int(next.levels.size()) - 1});
    // The points are independent: shared out among OpenCV's worker threads, in chunks of 16.
    const Tracker tracker{prev, next, from, to, status, params, maxLevel};
    cv::parallel_for_(cv::Range(0, int(from.size())), tracker, double(from.size()) / 16.0);
}

}  // namespace impasto
