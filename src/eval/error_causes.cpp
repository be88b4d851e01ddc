#include "eval/error_causes.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <glm/common.hpp>
#include <opencv2/imgproc.hpp>

namespace impasto {
namespace {

uint64_t keyOf(const StrokeShape& s) { return (uint64_t(uint32_t(s.layer)) << 32) | s.id; }

ErrorCause causeOf(const StrokeShape& s, const StrokeShape* before) {
    switch (s.change) {
        case StrokeChange::Born: return s.opacity < 1.f ? ErrorCause::FadingIn : ErrorCause::BornOpaque;
        case StrokeChange::GapFill: return ErrorCause::GapFill;
        case StrokeChange::Retiring: return ErrorCause::FadingOut;
        default: break;
    }
    if (!before) return ErrorCause::BornOpaque;  // carried, yet not in the frame before: a dump cut short
    if (std::abs(s.opacity - before->opacity) > 1e-3f) return ErrorCause::FadingIn;
    if (s.change == StrokeChange::Reshaped) return ErrorCause::Reshaped;
    if (s.change == StrokeChange::Extended) return ErrorCause::Extended;
    if (s.change == StrokeChange::Shortened) return ErrorCause::Shortened;
    const glm::vec3 d = glm::abs(s.colour - before->colour);
    return std::max({d.r, d.g, d.b}) > kRecolouredStep ? ErrorCause::Recoloured : ErrorCause::Kept;
}

// The stroke's footprint: its control polygon as wide as the stroke plus a pixel of soft edge each side.
void drawFootprint(cv::Mat& labels, const std::vector<cv::Point>& points, float widthPx, uint8_t value) {
    const int thickness = std::max(1, int(std::lround(widthPx)) + 2);
    if (points.size() == 1) cv::circle(labels, points[0], (thickness + 1) / 2, value, cv::FILLED);
    else cv::polylines(labels, points, false, value, thickness, cv::LINE_8);
}

std::vector<cv::Point> pixelsOf(const std::vector<glm::vec2>& points) {
    std::vector<cv::Point> out;
    out.reserve(points.size());
    for (glm::vec2 p : points) out.emplace_back(int(std::lround(p.x)), int(std::lround(p.y)));
    return out;
}

// Frame t-1's points carried into frame t along the input's flow.
std::vector<cv::Point> movedPixelsOf(const std::vector<glm::vec2>& points, const cv::Mat& backwardFlow) {
    std::vector<cv::Point> out;
    out.reserve(points.size());
    for (glm::vec2 p : points) {
        const int x = std::clamp(int(std::lround(p.x)), 0, backwardFlow.cols - 1);
        const int y = std::clamp(int(std::lround(p.y)), 0, backwardFlow.rows - 1);
        const cv::Vec2f f = backwardFlow.at<cv::Vec2f>(y, x);
        out.emplace_back(int(std::lround(p.x + f[0])), int(std::lround(p.y + f[1])));
    }
    return out;
}

bool quiet(uint8_t label) {
    const auto c = ErrorCause(label);
    return c == ErrorCause::Kept || c == ErrorCause::Recoloured || c == ErrorCause::NoStroke;
}

}  // namespace

const char* toString(ErrorCause c) {
    switch (c) {
        case ErrorCause::FadingIn: return "fading in";
        case ErrorCause::BornOpaque: return "born opaque";
        case ErrorCause::GapFill: return "gap fill";
        case ErrorCause::Vanished: return "vanished";
        case ErrorCause::FadingOut: return "fading out";
        case ErrorCause::Reshaped: return "reshaped";
        case ErrorCause::Extended: return "extended";
        case ErrorCause::Shortened: return "shortened";
        case ErrorCause::Recoloured: return "recoloured";
        case ErrorCause::Kept: return "kept";
        case ErrorCause::NoStroke: return "no stroke";
    }
    return "?";
}

cv::Vec3b errorCauseColour(ErrorCause c) {
    switch (c) {
        case ErrorCause::FadingIn: return {80, 220, 80};     // green
        case ErrorCause::BornOpaque: return {255, 230, 0};   // yellow
        case ErrorCause::GapFill: return {255, 140, 0};      // orange
        case ErrorCause::Vanished: return {255, 40, 40};     // red
        case ErrorCause::FadingOut: return {230, 60, 230};   // magenta
        case ErrorCause::Reshaped: return {0, 220, 255};     // cyan
        case ErrorCause::Extended: return {60, 110, 255};    // blue
        case ErrorCause::Shortened: return {150, 90, 255};   // violet
        case ErrorCause::Recoloured: return {200, 160, 120}; // tan
        case ErrorCause::Kept: return {255, 255, 255};       // white
        case ErrorCause::NoStroke: return {128, 128, 128};
    }
    return {0, 0, 0};
}

cv::Mat errorCauseLabels(cv::Size size, const std::vector<StrokeShape>& previous,
                         const std::vector<StrokeShape>& current, const cv::Mat& backwardFlow) {
    std::unordered_map<uint64_t, const StrokeShape*> before, now;
    for (const StrokeShape& s : previous) before[keyOf(s)] = &s;
    for (const StrokeShape& s : current) now[keyOf(s)] = &s;

    cv::Mat labels(size, CV_8U, cv::Scalar(uint8_t(ErrorCause::NoStroke)));
    for (const StrokeShape& s : current) {  // draw order: the topmost stroke ends up owning the pixel
        const auto it = before.find(keyOf(s));
        drawFootprint(labels, pixelsOf(s.points), s.widthPx,
                      uint8_t(causeOf(s, it == before.end() ? nullptr : it->second)));
    }
    // The old places of strokes that left or changed shape, over the pixels nothing new explains.
    const bool moved = backwardFlow.size() == size && backwardFlow.type() == CV_32FC2;
    cv::Mat old(size, CV_8U, cv::Scalar(uint8_t(ErrorCause::NoStroke)));
    for (const StrokeShape& s : previous) {
        const auto it = now.find(keyOf(s));
        ErrorCause c = ErrorCause::Vanished;
        if (it != now.end()) {
            c = causeOf(*it->second, &s);
            if (c != ErrorCause::Reshaped && c != ErrorCause::Extended && c != ErrorCause::Shortened) continue;
        }
        drawFootprint(old, moved ? movedPixelsOf(s.points, backwardFlow) : pixelsOf(s.points), s.widthPx, uint8_t(c));
    }
    for (int y = 0; y < size.height; ++y) {
        uint8_t* l = labels.ptr<uint8_t>(y);
        const uint8_t* o = old.ptr<uint8_t>(y);
        for (int x = 0; x < size.width; ++x)
            if (o[x] != uint8_t(ErrorCause::NoStroke) && quiet(l[x])) l[x] = o[x];
    }
    return labels;
}

void ErrorCauseMeter::add(const cv::Mat& errorMap, const cv::Mat& mask, const cv::Mat& labels) {
    CV_Assert(errorMap.type() == CV_32F && mask.type() == CV_8U && labels.type() == CV_8U &&
              errorMap.size() == mask.size() && errorMap.size() == labels.size());
    std::array<double, kErrorCauseCount> error{}, pixels{};
    std::vector<float> values;
    values.reserve(errorMap.total());
    double total = 0;
    for (int y = 0; y < errorMap.rows; ++y) {
        const float* e = errorMap.ptr<float>(y);
        const uint8_t* m = mask.ptr<uint8_t>(y);
        const uint8_t* l = labels.ptr<uint8_t>(y);
        for (int x = 0; x < errorMap.cols; ++x) {
            if (!m[x]) continue;
            const size_t c = std::min<size_t>(l[x], kErrorCauseCount - 1);
            error[c] += e[x];
            pixels[c] += 1;
            values.push_back(e[x]);
            total += e[x];
        }
    }
    const double kept = double(values.size());
    if (kept > 0) {
        for (size_t c = 0; c < kErrorCauseCount; ++c) {
            error[c] /= kept;
            pixels[c] /= kept;
        }
        const size_t worst = std::max<size_t>(1, values.size() / 20);
        std::nth_element(values.begin(), values.begin() + long(worst), values.end(), std::greater<float>());
        double top = 0;
        for (size_t i = 0; i < worst; ++i) top += values[i];
        sums_.worstFivePercentShare += total > 0 ? top / total : 0;
    }
    for (size_t c = 0; c < kErrorCauseCount; ++c) {
        sums_.error[c] += error[c];
        sums_.pixelShare[c] += pixels[c];
    }
    sums_.perFrame.push_back(error);
    ++sums_.frames;
}

ErrorCauses ErrorCauseMeter::result() const {
    ErrorCauses r = sums_;
    if (r.frames == 0) return r;
    for (size_t c = 0; c < kErrorCauseCount; ++c) {
        r.error[c] /= r.frames;
        r.pixelShare[c] /= r.frames;
    }
    r.worstFivePercentShare /= r.frames;
    return r;
}

cv::Mat drawTemporalError(const cv::Mat& outputRgb, const cv::Mat& errorMap, const cv::Mat& labels) {
    CV_Assert(outputRgb.type() == CV_8UC3 && errorMap.size() == outputRgb.size() && labels.size() == outputRgb.size());
    cv::Mat view(outputRgb.size(), CV_8UC3);
    for (int y = 0; y < view.rows; ++y) {
        const auto* o = outputRgb.ptr<cv::Vec3b>(y);
        const float* e = errorMap.ptr<float>(y);
        const uint8_t* l = labels.ptr<uint8_t>(y);
        const uint8_t* below = labels.ptr<uint8_t>(std::min(y + 1, view.rows - 1));
        auto* v = view.ptr<cv::Vec3b>(y);
        for (int x = 0; x < view.cols; ++x) {
            const cv::Vec3b tint = errorCauseColour(ErrorCause(std::min<int>(l[x], int(kErrorCauseCount) - 1)));
            const bool edge = !quiet(l[x]) && (l[std::min(x + 1, view.cols - 1)] != l[x] || below[x] != l[x]);
            const float heat = std::max(edge ? 0.35f : 0.f, std::min(1.f, std::sqrt(e[x] / 0.25f)));
            for (int c = 0; c < 3; ++c)
                v[x][c] = cv::saturate_cast<uint8_t>(0.25f * o[x][c] * (1.f - heat) + heat * tint[c]);
        }
    }
    return view;
}

}  // namespace impasto
