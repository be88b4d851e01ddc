// A frame brought to the painting's size (--size): every host that paints files or a window resizes
// the same way, so their paintings of one input are the same bytes.
#pragma once

#include <optional>

#include <opencv2/core/mat.hpp>

namespace impasto {

// `rgb` itself when no size is asked or it has it already; else resized, by area when shrinking and
// bicubically when growing.
cv::Mat fittedFrame(const cv::Mat& rgb, std::optional<cv::Size> size);

}  // namespace impasto
