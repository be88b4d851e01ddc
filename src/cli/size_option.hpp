// The WxH option (--size) of paint and bench.
#pragma once

#include <string>

#include <opencv2/core/types.hpp>

namespace impasto::cli {

// "1024x768" -> {1024, 768}; anything else, or a zero side, throws UsageError naming the text.
cv::Size parseSize(const std::string& text);

}  // namespace impasto::cli
