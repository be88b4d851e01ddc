// Farneback's dense flow (Farneback 2003, "Two-Frame Motion Estimation Based on Polynomial Expansion"):
// each neighbourhood of both frames is approximated by a quadratic polynomial (a Gaussian-weighted least
// squares fit), and the displacement is what best maps the first frame's polynomials onto the second's,
// averaged over a window, iterated and run coarse to fine. The parameters default to OpenCV's documented
// calcOpticalFlowFarneback settings for video.
#pragma once

#include <opencv2/core/mat.hpp>

namespace impasto {

struct FarnebackParams {
    double pyramidScale = 0.5;  // each level this much smaller than the one below
    int levels = 3;             // pyramid levels, the frame included
    int window = 15;            // the box window the displacement constraints are averaged over
    int iterations = 3;         // per level
    int polyN = 5;              // the polynomial fit's neighbourhood radius (pixels)
    double polySigma = 1.2;     // the Gaussian applicability's standard deviation (pixels)
};

// CV_32FC2 flow from prev to cur (both CV_8UC1 of one size): the content at p in prev is at p + flow(p).
cv::Mat farnebackFlow(const cv::Mat& prevGrey, const cv::Mat& curGrey, const FarnebackParams& params);

}  // namespace impasto
