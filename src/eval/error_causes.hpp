// Where a curly painting's temporal warping error comes from (`impasto eval --explain`): each pixel of E_t
// (eval/temporal_error.hpp) is charged to what frame t did to the stroke painting it, as the dump's
// shapes_%05d.csv record it (io/stroke_dump.hpp): the topmost stroke of frame t decides, except where a
// stroke of frame t-1 vanished or changed its shape, whose old place (carried into frame t by the input's
// flow) is charged to that instead, unless a new or fading stroke already explains the pixel.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "eval/stroke_stats.hpp"

namespace impasto {

enum class ErrorCause : uint8_t {
    FadingIn,    // born with a fade, or still ramping up its opacity
    BornOpaque,  // born at full opacity where its layer had become sparse
    GapFill,     // born at full opacity to close a coverage hole
    Vanished,    // in frame t-1, gone in frame t without fading
    FadingOut,   // retiring
    Reshaped,    // re-traced and blended (its old and its new place)
    Extended,    // grown at its end (its old and its new place)
    Shortened,   // cut back at its end (its old and its new place)
    Recoloured,  // kept its shape, its colour moved by more than kRecolouredStep in a channel
    Kept,        // the warp moved it, nothing else changed
    NoStroke,    // no stroke paints the pixel
};
constexpr size_t kErrorCauseCount = 11;
const char* toString(ErrorCause c);  // "fading in", "born opaque", ...

// A channel step of a kept stroke's colour (0..1) above which it counts as recoloured: one 8-bit level.
constexpr float kRecolouredStep = 1.f / 255.f;

// Frame t's cause per pixel (CV_8U, ErrorCause values). previous and current: the shapes of frames t-1 and
// t; backwardFlow: the input's flow from t-1 to t (CV_32FC2 of the frame size).
cv::Mat errorCauseLabels(cv::Size size, const std::vector<StrokeShape>& previous,
                         const std::vector<StrokeShape>& current, const cv::Mat& backwardFlow);

struct ErrorCauses {
    int frames = 0;  // frames explained (E_1 ...)
    // Each cause's part of E (its pixels' error over the kept pixels, averaged over frames): the parts add
    // up to E. perFrame[t-1] the same for E_t.
    std::array<double, kErrorCauseCount> error{};
    std::array<double, kErrorCauseCount> pixelShare{};  // mean share of the kept pixels
    std::vector<std::array<double, kErrorCauseCount>> perFrame;
    double worstFivePercentShare = 0;  // mean share of a frame's error in its worst 5% of kept pixels
};

class ErrorCauseMeter {
public:
    // errorMap and mask as TemporalErrorMeter::lastErrorMap() / lastMask(); labels from errorCauseLabels.
    void add(const cv::Mat& errorMap, const cv::Mat& mask, const cv::Mat& labels);
    ErrorCauses result() const;

private:
    ErrorCauses sums_;
};

// A picture of frame t's error (CV_8UC3 RGB): the painting darkened, each pixel's error over it in its
// cause's colour (sqrt scale, full at a squared RGB distance of 0.25; kept strokes white), and the outline of
// every region charged to a stroke that did anything but stay (errorCauseColour gives the legend).
cv::Mat drawTemporalError(const cv::Mat& outputRgb, const cv::Mat& errorMap, const cv::Mat& labels);
cv::Vec3b errorCauseColour(ErrorCause c);  // RGB

}  // namespace impasto
