// Temporal warping error (Lai et al. 2018, "Learning Blind Video Temporal Consistency", §4): how much an
// output video changes between frames beyond what the input's own motion explains. Lower is steadier.
//
// For each t >= 1: dense flow on the INPUT from frame t to t-1 (DIS, medium preset, on grey frames); the
// output's frame t-1 warped into t along it (bilinear); pixels masked where the flow is occluded (a
// forward-backward check) or points out of the frame; E_t = the mean over unmasked pixels of
// ||O_t - W(O_t-1)||^2, summed over R, G, B in [0,1]. E = the mean of E_t.
// The same formula on the input itself (I instead of O) is the floor: what flow errors and lighting
// changes cost even a perfectly coherent output.
#pragma once

#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/video/tracking.hpp>

namespace impasto {

class FrameSource;

struct TemporalError {
    double error = 0, inputFloor = 0;  // E of the output, and of the input
    int frames = 0;                    // frames compared; perFrame holds frames - 1 values (E_1 ...)
    std::vector<double> perFrame, perFrameFloor;
    double validShare = 0;             // mean share of pixels the mask kept (1 = none occluded)
};

// Frames added one at a time, so a long clip never has to be in memory: keeps only the previous pair.
class TemporalErrorMeter {
public:
    TemporalErrorMeter();
    // CV_8UC3 RGB, input and output of one size, the same for every frame; Error otherwise.
    void add(const cv::Mat& inputRgb, const cv::Mat& outputRgb);
    TemporalError result() const;
    // The last frame's ||O_t - W(O_t-1)||^2 per pixel (CV_32F, 0 where the mask drops the pixel); empty
    // until a second frame is added. Its masked mean is that frame's E_t.
    const cv::Mat& lastErrorMap() const { return lastError_; }
    const cv::Mat& lastMask() const { return lastMask_; }          // CV_8U, 255 where the pixel counts
    const cv::Mat& lastBackwardFlow() const { return lastBackward_; }  // CV_32FC2, frame t-1 -> t

private:
    cv::Ptr<cv::DISOpticalFlow> flow_;
    cv::Mat prevGrey_, prevInput_, prevOutput_;  // CV_8U, CV_32FC3 in [0,1], CV_32FC3 in [0,1]
    cv::Mat lastError_, lastMask_, lastBackward_;
    TemporalError progress_;
    double validSum_ = 0;
};

// Both lists frame by frame (equal counts, sizes as above).
TemporalError temporalWarpingError(const std::vector<cv::Mat>& inputRgb, const std::vector<cv::Mat>& outputRgb);

// Reads both sources until either ends, or after maxFrames frames (0 = all).
TemporalError temporalWarpingError(FrameSource& input, FrameSource& output, int maxFrames = 0);

// The forward-backward check alone (exposed for the tests). forward: flow t -> t-1, backward: t-1 -> t, both
// CV_32FC2 of one size. Returns CV_8U, 255 where a pixel counts: its target x + f(x) lies inside the frame and
// |f(x) + b(x + f(x))|^2 <= 0.01 (|f(x)|^2 + |b(x + f(x))|^2) + 0.5.
cv::Mat consistentFlowMask(const cv::Mat& forward, const cv::Mat& backward);

}  // namespace impasto
