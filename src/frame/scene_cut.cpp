#include "frame/scene_cut.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace impasto {

cv::Mat SceneCutDetector::histogram(const cv::Mat& rgb8) {
    // A 160-px wide copy is plenty for a colour histogram and costs well under a millisecond.
    double scale = std::min(1.0, 160.0 / std::max(1, rgb8.cols));
    cv::Mat small, hsv, hist;
    cv::resize(rgb8, small, cv::Size(), scale, scale, cv::INTER_AREA);
    cv::cvtColor(small, hsv, cv::COLOR_RGB2HSV);
    const int channels[] = {0, 1};
    const int bins[] = {30, 16};
    const float hueRange[] = {0, 180}, satRange[] = {0, 256};
    const float* ranges[] = {hueRange, satRange};
    cv::calcHist(&hsv, 1, channels, cv::Mat(), hist, 2, bins, ranges);
    cv::normalize(hist, hist, 1.0, 0.0, cv::NORM_L1);
    return hist;
}

double SceneCutDetector::distance(const cv::Mat& a, const cv::Mat& b) {
    if (a.empty() || b.empty()) return 1.0;
    return cv::compareHist(a, b, cv::HISTCMP_BHATTACHARYYA);
}

}  // namespace impasto
