// Scene cuts: a colour histogram per frame, compared with the last frame that was tracked. A cut
// repaints from scratch at once (Chen 2011 §3.2.3: re-initialise when the scene has changed).
#pragma once

#include <opencv2/core/mat.hpp>

namespace impasto {

class SceneCutDetector {
public:
    // Hue-saturation histogram of a small copy of the frame (RGB8).
    static cv::Mat histogram(const cv::Mat& rgb8);
    // Bhattacharyya distance, 0 = same colours, 1 = nothing in common.
    static double distance(const cv::Mat& a, const cv::Mat& b);
};

}  // namespace impasto
