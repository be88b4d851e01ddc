#include "io/video_info.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "base/error.hpp"
#include "io/atomic_file.hpp"
#include "io/image_io.hpp"

namespace impasto {
namespace fs = std::filesystem;

namespace {

// Where a %d or %0Nd conversion starts at text[i] (which is '%'): its length, and the field width.
struct Conversion {
    size_t length = 0;  // 0 = not a conversion
    int width = 0;
};

Conversion conversionAt(const std::string& text, size_t i) {
    size_t j = i + 1;
    int width = 0;
    if (j < text.size() && text[j] == '0') {
        ++j;
        size_t digits = 0;
        while (j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]))) {
            width = width * 10 + (text[j] - '0');
            ++j;
            ++digits;
        }
        if (digits == 0 || width > 32) return {};
    }
    if (j < text.size() && text[j] == 'd') return {j + 1 - i, width};
    return {};
}

}  // namespace

std::string lowerExtension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return ext.empty() ? ext : ext.substr(1);
}

bool isVideoPath(const std::string& path) {
    static const std::array<const char*, 16> kVideoExtensions = {
        "mp4", "m4v", "mov", "avi", "mkv", "webm", "mpg", "mpeg", "ts", "mts", "m2ts", "wmv", "flv", "3gp", "ogv",
        "mxf"};
    const std::string ext = lowerExtension(path);
    return std::any_of(kVideoExtensions.begin(), kVideoExtensions.end(), [&](const char* e) { return ext == e; });
}

bool isSequencePattern(const std::string& path) {
    for (size_t i = 0; i < path.size(); ++i) {
        if (path[i] != '%') continue;
        if (i + 1 < path.size() && path[i + 1] == '%') {
            ++i;  // "%%" is a literal percent sign, as in printf
            continue;
        }
        if (conversionAt(path, i).length > 0) return true;
    }
    return false;
}

std::string formatSequencePath(const std::string& pattern, int index) {
    std::string out;
    for (size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] != '%') {
            out += pattern[i];
            continue;
        }
        if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
            out += '%';
            ++i;
            continue;
        }
        const Conversion c = conversionAt(pattern, i);
        if (c.length == 0) {
            out += '%';
            continue;
        }
        char number[48];
        std::snprintf(number, sizeof number, "%0*d", c.width, index);
        out += number;
        i += c.length - 1;
    }
    return out;
}

void checkVideoOutputPath(const std::string& path) {
    if (isSequencePattern(path)) {
        checkImageOutputPath(formatSequencePath(path, 0));
        return;
    }
    static const std::array<const char*, 6> kWritable = {"mp4", "m4v", "mov", "avi", "mkv", "webm"};
    const std::string ext = lowerExtension(path);
    if (ext.empty()) throw UsageError("output '" + path + "' has no extension, so its video format is unknown");
    if (std::none_of(kWritable.begin(), kWritable.end(), [&](const char* e) { return ext == e; }))
        throw UsageError("unknown video format '." + ext + "' for '" + path +
                         "' (write mp4, m4v, mov, avi, mkv, webm or an image pattern such as f_%05d.png)");

    checkWritableTarget(path);
}

}  // namespace impasto
