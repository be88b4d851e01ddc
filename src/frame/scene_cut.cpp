#include "frame/scene_cut.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace impasto {

cv::Mat SceneCutDetector::histogram(const cv::Mat& rgb8) {
    // A copy about 160 px wide is plenty for a colour histogram. It is shrunk by a whole factor (the
    // mean of each f x f block; the last < f columns and rows are left out): OpenCV's area resize has
    // a fast path for that, while a fractional factor costs more than the feature tracking itself
    // (29M instructions at 1024x768).
    const int factor = std::max(1, std::min(rgb8.cols / 160, rgb8.rows));
    cv::Mat small, hsv, hist;
    if (factor > 1) {
        const cv::Size blocks(rgb8.cols / factor, rgb8.rows / factor);
        const cv::Mat whole = rgb8(cv::Rect(0, 0, blocks.width * factor, blocks.height * factor));
        if (factor % 2 == 0 && factor > 2) {
            // Halved first: OpenCV's 2x2 average is vectorised, its f x f one is not. Rounded twice, the
            // histogram moves less than a few pixels of motion move it (tests/track_features_test.cpp).
            cv::Mat half;
            cv::resize(whole, half, cv::Size(whole.cols / 2, whole.rows / 2), 0, 0, cv::INTER_AREA);
            cv::resize(half, small, blocks, 0, 0, cv::INTER_AREA);
        } else {
            cv::resize(whole, small, blocks, 0, 0, cv::INTER_AREA);
        }
    } else {
        small = rgb8;
    }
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
