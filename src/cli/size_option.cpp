#include "cli/size_option.hpp"

#include <regex>

#include "base/error.hpp"

namespace impasto::cli {

cv::Size parseSize(const std::string& text) {
    static const std::regex pattern(R"((\d{1,6})x(\d{1,6}))");
    std::smatch m;
    if (!std::regex_match(text, m, pattern))
        throw UsageError("invalid --size '" + text + "': expected WxH, e.g. 1024x768");
    const int w = std::stoi(m[1]), h = std::stoi(m[2]);
    if (w <= 0 || h <= 0) throw UsageError("invalid --size '" + text + "': width and height must be positive");
    return {w, h};
}

}  // namespace impasto::cli
