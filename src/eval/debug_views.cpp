#include "eval/debug_views.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <system_error>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "io/image_io.hpp"

namespace impasto {

namespace {

void requireRgb8(const cv::Mat& m, const char* what) {
    if (m.empty() || m.type() != CV_8UC3)
        throw Error(std::string(what) + ": expected a non-empty 8-bit RGB image (CV_8UC3)");
}

// Fully saturated, fairly dark hues read well as thin lines on white.
cv::Scalar colourForId(uint32_t id) {
    uint32_t h = id * 2654435761u;
    h ^= h >> 15;
    const float hue = float(h % 360u) / 60.f;
    const float x = 1.f - std::abs(std::fmod(hue, 2.f) - 1.f);
    float r = 0, g = 0, b = 0;
    switch (int(hue)) {
        case 0: r = 1, g = x; break;
        case 1: r = x, g = 1; break;
        case 2: g = 1, b = x; break;
        case 3: g = x, b = 1; break;
        case 4: r = x, b = 1; break;
        default: r = 1, b = x; break;
    }
    constexpr float value = 200.f;
    return cv::Scalar(r * value, g * value, b * value);
}

cv::Vec3f tintFor(DetailClass c) {
    switch (c) {
        case DetailClass::Textureless: return {60.f, 120.f, 240.f};
        case DetailClass::Middle: return {245.f, 205.f, 40.f};
        case DetailClass::High: return {235.f, 40.f, 40.f};
    }
    return {128.f, 128.f, 128.f};
}

}  // namespace

cv::Mat drawTensorField(const cv::Mat& rgb, const TensorPyramid& pyramid, int level, float spacingPx) {
    requireRgb8(rgb, "drawTensorField");
    if (level < 0 || level >= int(pyramid.levels.size()))
        throw Error("drawTensorField: level " + std::to_string(level) + " is not in the pyramid (" +
                    std::to_string(pyramid.levels.size()) + " levels)");
    if (!(spacingPx >= 2.f)) throw Error("drawTensorField: spacing must be at least 2 pixels");

    cv::Mat view;
    // Faded so the black segments stand out on any photo, as in Chen 2011 Fig. 4.
    cv::addWeighted(rgb, 0.45, cv::Mat(rgb.size(), rgb.type(), cv::Scalar::all(255)), 0.55, 0.0, view);
    const float sx = pyramid.imageWidth > 0 ? float(pyramid.imageWidth) / float(rgb.cols) : 1.f;
    const float sy = pyramid.imageHeight > 0 ? float(pyramid.imageHeight) / float(rgb.rows) : 1.f;
    const float halfLength = 0.4f * spacingPx;
    for (float y = spacingPx * 0.5f; y < float(rgb.rows); y += spacingPx) {
        for (float x = spacingPx * 0.5f; x < float(rgb.cols); x += spacingPx) {
            const glm::vec2 d = pyramid.strokeDirection(level, {x * sx, y * sy});
            // The direction is in pyramid pixels; undo the scale so it stays right on a resized view.
            cv::Point2f dir(d.x / sx, d.y / sy);
            const float len = std::hypot(dir.x, dir.y);
            if (len > 0.f) dir *= halfLength / len;
            const cv::Point2f c(x, y);
            cv::line(view, c - dir, c + dir, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
        }
    }
    return view;
}

cv::Mat drawStrokeSkeletons(cv::Size size, const std::vector<Stroke>& strokes, int layer) {
    if (size.width <= 0 || size.height <= 0) throw Error("drawStrokeSkeletons: empty image size");
    cv::Mat view(size, CV_8UC3, cv::Scalar::all(255));
    // cv::polylines draws at integer positions; 4 bits of sub-pixel precision keep short strokes smooth.
    constexpr int shift = 4;
    constexpr float scale = float(1 << shift);
    for (const Stroke& s : strokes) {
        if ((layer >= 0 && s.layer != layer) || s.controlPoints.empty()) continue;
        std::vector<cv::Point> points;
        points.reserve(s.controlPoints.size());
        for (const glm::vec2& p : s.controlPoints)
            points.emplace_back(int(std::lround(p.x * scale)), int(std::lround(p.y * scale)));
        const cv::Scalar colour = colourForId(s.id);
        if (points.size() > 1) cv::polylines(view, points, false, colour, 1, cv::LINE_AA, shift);
        cv::circle(view, points.front(), 2 << shift, colour, cv::FILLED, cv::LINE_AA, shift);
    }
    return view;
}

namespace {

// One in n strokes, picked by a hash of the id: ids follow the initial grid, and id % n would draw columns.
bool picked(uint32_t id, int everyNth) {
    uint32_t h = id;  // lowbias32 (C. Wellons): neighbouring ids land far apart
    h ^= h >> 16, h *= 0x7feb352du, h ^= h >> 15, h *= 0x846ca68bu, h ^= h >> 16;
    return h % uint32_t(everyNth) == 0;
}

constexpr int kShift = 4;  // cv::line at 1/16 px
cv::Point subpixel(glm::vec2 p) {
    return {int(std::lround(p.x * float(1 << kShift))), int(std::lround(p.y * float(1 << kShift)))};
}

}  // namespace

cv::Mat drawImpressionistStrokes(const cv::Mat& rgb, const std::vector<ImpressionistStroke>& strokes, bool clipped,
                                 int everyNth) {
    requireRgb8(rgb, "drawImpressionistStrokes");
    if (everyNth < 1) throw Error("drawImpressionistStrokes: everyNth must be >= 1");
    cv::Mat view;
    cv::addWeighted(rgb, 0.3, cv::Mat(rgb.size(), rgb.type(), cv::Scalar::all(255)), 0.7, 0.0, view);
    for (const ImpressionistStroke& s : strokes) {
        if (!picked(s.id, everyNth)) continue;
        const glm::vec2 half = 0.5f * s.length * s.direction;
        const glm::vec2 a = clipped ? s.end2 : s.centre - half, b = clipped ? s.end1 : s.centre + half;
        const cv::Scalar colour(s.colour.r * 255.f, s.colour.g * 255.f, s.colour.b * 255.f);
        cv::line(view, subpixel(a), subpixel(b), colour, 2, cv::LINE_AA, kShift);
    }
    return view;
}

cv::Mat drawImpressionistHeadings(const cv::Mat& rgb, const std::vector<ImpressionistStroke>& strokes, int everyNth) {
    requireRgb8(rgb, "drawImpressionistHeadings");
    if (everyNth < 1) throw Error("drawImpressionistHeadings: everyNth must be >= 1");
    cv::Mat view;
    cv::addWeighted(rgb, 0.45, cv::Mat(rgb.size(), rgb.type(), cv::Scalar::all(255)), 0.55, 0.0, view);
    for (const ImpressionistStroke& s : strokes) {
        if (!picked(s.id, everyNth)) continue;
        const float a = strokeAngle(s) - s.dAngle;
        const glm::vec2 half = 3.f * glm::vec2(std::cos(a), std::sin(a));
        cv::line(view, subpixel(s.centre - half), subpixel(s.centre + half), cv::Scalar::all(20), 1, cv::LINE_AA, kShift);
    }
    return view;
}

cv::Mat drawEdgeMagnitude(const cv::Mat& magnitude) {
    if (magnitude.empty() || magnitude.type() != CV_32F) throw Error("drawEdgeMagnitude: expected a CV_32F image");
    std::vector<float> values(magnitude.begin<float>(), magnitude.end<float>());
    const size_t k = values.size() * 99 / 100;
    std::nth_element(values.begin(), values.begin() + long(k), values.end());
    const float top = std::max(values[k], 1e-6f);
    cv::Mat grey, view;
    magnitude.convertTo(grey, CV_8U, 255.0 / top);
    cv::cvtColor(grey, view, cv::COLOR_GRAY2RGB);
    return view;
}

cv::Mat drawDetailClasses(const cv::Mat& rgb, const DetailMap& detail) {
    requireRgb8(rgb, "drawDetailClasses");
    if (detail.width <= 0 || detail.height <= 0 || detail.cls.size() != size_t(detail.width) * detail.height)
        throw Error("drawDetailClasses: the detail map is empty or inconsistent");
    cv::Mat view(rgb.size(), CV_8UC3);
    constexpr float tint = 0.5f;
    for (int y = 0; y < rgb.rows; ++y) {
        const auto* src = rgb.ptr<cv::Vec3b>(y);
        auto* dst = view.ptr<cv::Vec3b>(y);
        for (int x = 0; x < rgb.cols; ++x) {
            const cv::Vec3f t = tintFor(detail.atPixel({float(x) + 0.5f, float(y) + 0.5f}));
            for (int c = 0; c < 3; ++c)
                dst[x][c] = cv::saturate_cast<uint8_t>((1.f - tint) * float(src[x][c]) + tint * t[c]);
        }
    }
    return view;
}

cv::Mat drawFeatureMatches(const cv::Mat& previousRgb, const cv::Mat& currentRgb, const FeatureMatches& m) {
    requireRgb8(previousRgb, "drawFeatureMatches");
    requireRgb8(currentRgb, "drawFeatureMatches");
    cv::Mat out;
    cv::hconcat(previousRgb, currentRgb, out);
    const float offset = float(previousRgb.cols);
    for (size_t i = 0; i < m.previous.size() && i < m.current.size(); ++i) {
        cv::Scalar c = colourForId(uint32_t(i));
        cv::Point2f a(m.previous[i].x, m.previous[i].y), b(m.current[i].x + offset, m.current[i].y);
        cv::line(out, a, b, c, 1, cv::LINE_AA);
        cv::circle(out, a, 3, c, 1, cv::LINE_AA);
        cv::circle(out, b, 3, c, 1, cv::LINE_AA);
    }
    return out;
}

cv::Mat drawAnchorWarp(const cv::Mat& currentRgb, const std::vector<glm::vec2>& before,
                       const std::vector<glm::vec2>& after) {
    requireRgb8(currentRgb, "drawAnchorWarp");
    cv::Mat out;
    cv::addWeighted(currentRgb, 0.35, cv::Mat(currentRgb.size(), CV_8UC3, cv::Scalar::all(255)), 0.65, 0, out);
    for (size_t i = 0; i < before.size() && i < after.size(); ++i) {
        cv::Point2f a(before[i].x, before[i].y), b(after[i].x, after[i].y);
        cv::line(out, a, b, cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
        cv::circle(out, a, 2, cv::Scalar(220, 30, 30), cv::FILLED, cv::LINE_AA);
        cv::circle(out, b, 2, cv::Scalar(30, 160, 30), cv::FILLED, cv::LINE_AA);
    }
    return out;
}

cv::Mat drawWarpMesh(const cv::Mat& currentRgb, const std::vector<WarpTriangle>& mesh) {
    requireRgb8(currentRgb, "drawWarpMesh");
    cv::Mat out;
    cv::addWeighted(currentRgb, 0.35, cv::Mat(currentRgb.size(), CV_8UC3, cv::Scalar::all(255)), 0.65, 0, out);
    const auto point = [](glm::vec2 p) { return cv::Point2f(p.x, p.y); };
    // The ring's triangles first, so the matches' own edges stay on top where they share one.
    for (bool ring : {true, false})
        for (const WarpTriangle& t : mesh) {
            if (t.ring != ring) continue;
            const cv::Scalar colour = t.sliver ? cv::Scalar(240, 140, 20) : ring ? cv::Scalar(170, 170, 170)
                                                                                 : cv::Scalar(30, 80, 200);
            for (size_t k = 0; k < 3; ++k)
                cv::line(out, point(t.current[k]), point(t.current[(k + 1) % 3]), colour, 1, cv::LINE_AA);
        }
    for (const WarpTriangle& t : mesh)
        if (!t.ring)
            for (const glm::vec2& c : t.current)
                cv::circle(out, point(c), 2, cv::Scalar(20, 40, 120), cv::FILLED, cv::LINE_AA);
    return out;
}

void writeDebugPng(const std::string& dir, const std::string& name, const cv::Mat& rgb) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw Error("cannot create folder '" + dir + "': " + ec.message());
    std::filesystem::path file = std::filesystem::path(dir) / name;
    if (!file.has_extension()) file += ".png";
    writeImageAtomic(file.string(), rgb);
}

}  // namespace impasto
