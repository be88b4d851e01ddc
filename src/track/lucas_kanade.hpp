// Pyramidal Lucas-Kanade tracking of sparse points (Bouguet's pyramidal formulation of Lucas & Kanade
// 1981), written to behave as OpenCV's calcOpticalFlowPyrLK does for the same arguments: Gaussian
// pyramid by pyrDown, Scharr derivatives of the image tracked from, iterative Newton steps per level
// with bilinear sampling, the same termination and the same reasons for losing a point. It keeps
// OpenCV's fixed-point arithmetic too: 8-bit levels, 16-bit derivatives and 14-bit bilinear weights,
// so that a window is a few cache lines and its sums are exact integers. The core keeps it so that it
// does not load opencv_video (whose Debian build pulls in dnn and calib3d).
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

namespace impasto {

// One level: the image (CV_8U) and its x and y Scharr derivatives (CV_16S, 32 times the intensity
// gradient, unscaled as OpenCV keeps them), each padded by `border` pixels on every side (the image
// reflected, the derivatives zero, as OpenCV pads them) so a window that reaches past the edge still
// reads defined values.
struct LkLevel {
    cv::Mat image, dx, dy;  // padded, (rows + 2 border) x (cols + 2 border)
    cv::Size size;          // the level's own size, without the border
};

struct LkPyramid {
    std::vector<LkLevel> levels;  // levels[0] is the frame itself
    int border = 0;
};

// Builds up to `maxLevel` levels above the frame (fewer when a level would be no larger than the
// window), in `out`'s buffers when their sizes fit. grey8 is CV_8UC1.
void buildLkPyramid(const cv::Mat& grey8, int window, int maxLevel, LkPyramid& out);

struct LkParams {
    int window = 21;          // square window side in pixels (odd)
    int maxLevel = 3;         // pyramid levels above the frame; 0 tracks on the frame alone
    int maxIterations = 30;   // Newton steps per level at most
    double epsilon = 0.01;    // stop when a step is shorter than this (pixels)
    // A point is lost when the window's smaller structure-tensor eigenvalue, divided by the window's
    // area, is under this, in OpenCV's units (minEigThreshold: its derivatives are Scharr's, 32 times
    // the intensity gradient, and its tensor is scaled by 2^-20, so 1e-4 means a mean squared gradient of
    // 0.1024 grey levels per pixel).
    double minEigThreshold = 1e-4;
    bool useInitialFlow = false;  // `to` holds each point's starting guess on entry
};

// Tracks `from` (in prev's frame) into next's frame. `to` receives the positions, `status` 1 for a
// point found and 0 for one lost (its window left the image, or too little texture to solve). Both
// pyramids must be built for at least this window; the fewer levels of the two are used.
void trackLucasKanade(const LkPyramid& prev, const LkPyramid& next, const std::vector<cv::Point2f>& from,
                      std::vector<cv::Point2f>& to, std::vector<uint8_t>& status, const LkParams& params);

}  // namespace impasto
