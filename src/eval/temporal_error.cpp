#include "eval/temporal_error.hpp"

#include <string>

#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "io/frame_source.hpp"

namespace impasto {
namespace {

std::string sizeText(const cv::Size& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

// x + f(x) for every pixel: the sampling map of cv::remap.
cv::Mat targetsOf(const cv::Mat& flow) {
    cv::Mat map(flow.size(), CV_32FC2);
    for (int y = 0; y < flow.rows; ++y) {
        const auto* f = flow.ptr<cv::Vec2f>(y);
        auto* m = map.ptr<cv::Vec2f>(y);
        for (int x = 0; x < flow.cols; ++x) m[x] = {float(x) + f[x][0], float(y) + f[x][1]};
    }
    return map;
}

cv::Mat unitFloat(const cv::Mat& rgb8) {
    cv::Mat f;
    rgb8.convertTo(f, CV_32FC3, 1.0 / 255.0);
    return f;
}

// Mean over mask of the squared RGB distance between current and previous-warped-along-map; with perPixel,
// also each pixel's distance (CV_32F, 0 where the mask drops it).
double maskedWarpError(const cv::Mat& current, const cv::Mat& previous, const cv::Mat& map, const cv::Mat& mask,
                       int kept, cv::Mat* perPixel = nullptr) {
    if (perPixel) *perPixel = cv::Mat::zeros(current.size(), CV_32F);
    if (kept == 0) return 0;
    cv::Mat warped;
    cv::remap(previous, warped, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    double sum = 0;
    for (int y = 0; y < current.rows; ++y) {
        const auto* c = current.ptr<cv::Vec3f>(y);
        const auto* w = warped.ptr<cv::Vec3f>(y);
        const auto* m = mask.ptr<uint8_t>(y);
        float* p = perPixel ? perPixel->ptr<float>(y) : nullptr;
        for (int x = 0; x < current.cols; ++x) {
            if (!m[x]) continue;
            const cv::Vec3f d = c[x] - w[x];
            const float e = d.dot(d);
            sum += double(e);
            if (p) p[x] = e;
        }
    }
    return sum / kept;
}

void checkFrame(const cv::Mat& m, const char* which, int index) {
    if (m.empty() || m.type() != CV_8UC3)
        throw Error("temporal error: " + std::string(which) + " frame " + std::to_string(index) +
                    " is not an 8-bit RGB image");
}

}  // namespace

cv::Mat consistentFlowMask(const cv::Mat& forward, const cv::Mat& backward) {
    CV_Assert(forward.type() == CV_32FC2 && backward.type() == CV_32FC2 && forward.size() == backward.size());
    const cv::Mat map = targetsOf(forward);
    cv::Mat backAtTarget;
    cv::remap(backward, backAtTarget, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::Mat mask(forward.size(), CV_8U);
    const float maxX = float(forward.cols - 1), maxY = float(forward.rows - 1);
    for (int y = 0; y < forward.rows; ++y) {
        const auto* f = forward.ptr<cv::Vec2f>(y);
        const auto* b = backAtTarget.ptr<cv::Vec2f>(y);
        const auto* t = map.ptr<cv::Vec2f>(y);
        auto* m = mask.ptr<uint8_t>(y);
        for (int x = 0; x < forward.cols; ++x) {
            const bool inside = t[x][0] >= 0.f && t[x][1] >= 0.f && t[x][0] <= maxX && t[x][1] <= maxY;
            const cv::Vec2f loop = f[x] + b[x];
            const float tolerance = 0.01f * (f[x].dot(f[x]) + b[x].dot(b[x])) + 0.5f;
            m[x] = inside && loop.dot(loop) <= tolerance ? 255 : 0;
        }
    }
    return mask;
}

TemporalErrorMeter::TemporalErrorMeter() : flow_(cv::DISOpticalFlow::create(cv::DISOpticalFlow::PRESET_MEDIUM)) {}

void TemporalErrorMeter::add(const cv::Mat& inputRgb, const cv::Mat& outputRgb) {
    const int index = progress_.frames;
    checkFrame(inputRgb, "input", index);
    checkFrame(outputRgb, "output", index);
    if (inputRgb.size() != outputRgb.size())
        throw Error("temporal error: frame " + std::to_string(index) + " of the input is " + sizeText(inputRgb.size()) +
                    " but the output's is " + sizeText(outputRgb.size()));
    if (!prevGrey_.empty() && inputRgb.size() != prevGrey_.size())
        throw Error("temporal error: frame " + std::to_string(index) + " is " + sizeText(inputRgb.size()) +
                    ", expected " + sizeText(prevGrey_.size()) + " like the frames before");

    cv::Mat grey;
    cv::cvtColor(inputRgb, grey, cv::COLOR_RGB2GRAY);
    cv::Mat input = unitFloat(inputRgb), output = unitFloat(outputRgb);
    if (!prevGrey_.empty()) {
        cv::Mat forward, backward;  // t -> t-1 and t-1 -> t
        flow_->calc(grey, prevGrey_, forward);
        flow_->calc(prevGrey_, grey, backward);
        const cv::Mat mask = consistentFlowMask(forward, backward);
        const cv::Mat map = targetsOf(forward);
        lastMask_ = mask;
        lastBackward_ = backward;
        const int kept = cv::countNonZero(mask);
        // A frame the mask empties (a cut, a flash) has nothing to compare: it counts as 0, like a still.
        const double e = maskedWarpError(output, prevOutput_, map, mask, kept, &lastError_);
        const double floor = maskedWarpError(input, prevInput_, map, mask, kept);
        progress_.perFrame.push_back(e);
        progress_.perFrameFloor.push_back(floor);
        validSum_ += double(kept) / double(mask.total());
    }
    prevGrey_ = grey;
    prevInput_ = input;
    prevOutput_ = output;
    ++progress_.frames;
}

TemporalError TemporalErrorMeter::result() const {
    TemporalError r = progress_;
    r.error = r.inputFloor = r.validShare = 0;
    const size_t n = r.perFrame.size();
    if (n == 0) return r;
    for (size_t i = 0; i < n; ++i) {
        r.error += r.perFrame[i];
        r.inputFloor += r.perFrameFloor[i];
    }
    r.error /= double(n);
    r.inputFloor /= double(n);
    r.validShare = validSum_ / double(n);
    return r;
}

TemporalError temporalWarpingError(const std::vector<cv::Mat>& inputRgb, const std::vector<cv::Mat>& outputRgb) {
    if (inputRgb.size() != outputRgb.size())
        throw Error("temporal error: the input has " + std::to_string(inputRgb.size()) + " frames, the output " +
                    std::to_string(outputRgb.size()));
    TemporalErrorMeter meter;
    for (size_t i = 0; i < inputRgb.size(); ++i) meter.add(inputRgb[i], outputRgb[i]);
    return meter.result();
}

TemporalError temporalWarpingError(FrameSource& input, FrameSource& output, int maxFrames) {
    TemporalErrorMeter meter;
    cv::Mat in, out;
    for (int i = 0; maxFrames <= 0 || i < maxFrames; ++i) {
        if (!input.read(in) || !output.read(out)) break;
        meter.add(in, out);
    }
    return meter.result();
}

}  // namespace impasto
