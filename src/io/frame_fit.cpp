#include "io/frame_fit.hpp"

#include <opencv2/imgproc.hpp>

namespace impasto {

cv::Mat fittedFrame(const cv::Mat& rgb, std::optional<cv::Size> size) {
    if (!size || rgb.size() == *size) return rgb;
    cv::Mat resized;
    cv::resize(rgb, resized, *size, 0, 0, size->area() < rgb.size().area() ? cv::INTER_AREA : cv::INTER_CUBIC);
    return resized;
}

}  // namespace impasto
