#include "io/image_sequence.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <system_error>

#include "base/error.hpp"
#include "io/image_io.hpp"
#include "io/video_info.hpp"

namespace impasto {
namespace fs = std::filesystem;

namespace {

bool isDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

// The number a file name stands for in the pattern, if it is one of the pattern's names.
std::optional<int> indexInPattern(const std::string& name, const std::string& namePattern) {
    const size_t percent = namePattern.find('%');
    if (percent == std::string::npos) return std::nullopt;
    const std::string prefix = namePattern.substr(0, percent);
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) return std::nullopt;
    size_t end = prefix.size();
    while (end < name.size() && isDigit(name[end])) ++end;
    if (end == prefix.size() || end - prefix.size() > 9) return std::nullopt;
    const int index = std::stoi(name.substr(prefix.size(), end - prefix.size()));
    // Formatting the number back rules out other widths and other suffixes in one comparison.
    if (formatSequencePath(namePattern, index) != name) return std::nullopt;
    return index;
}

}  // namespace

bool naturalLess(const std::string& a, const std::string& b) {
    size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (isDigit(a[i]) && isDigit(b[j])) {
            size_t ie = i, je = j;
            while (ie < a.size() && isDigit(a[ie])) ++ie;
            while (je < b.size() && isDigit(b[je])) ++je;
            // Compare the runs as numbers without overflow: strip leading zeros, then length, then digits.
            size_t is = i, js = j;
            while (is + 1 < ie && a[is] == '0') ++is;
            while (js + 1 < je && b[js] == '0') ++js;
            if (ie - is != je - js) return ie - is < je - js;
            const int cmp = a.compare(is, ie - is, b, js, je - js);
            if (cmp != 0) return cmp < 0;
            if (ie - i != je - j) return ie - i < je - j;  // "01" after "1": any fixed tie-break will do
            i = ie;
            j = je;
        } else {
            if (a[i] != b[j]) return a[i] < b[j];
            ++i;
            ++j;
        }
    }
    return a.size() - i < b.size() - j;
}

std::vector<std::string> listSequenceFrames(const std::string& pattern, int* firstNumber) {
    const fs::path asPath(pattern);
    const fs::path folder = asPath.parent_path().empty() ? fs::path(".") : asPath.parent_path();
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
        throw Error("cannot read '" + pattern + "': folder '" + folder.string() + "' does not exist");

    auto exists = [](const std::string& p) {
        std::error_code e;
        return fs::is_regular_file(p, e);
    };
    std::optional<int> start;
    if (exists(formatSequencePath(pattern, 0)))
        start = 0;
    else if (exists(formatSequencePath(pattern, 1)))
        start = 1;
    else {
        const std::string namePattern = asPath.filename().string();
        for (const auto& entry : fs::directory_iterator(folder, ec)) {
            const auto index = indexInPattern(entry.path().filename().string(), namePattern);
            if (index && (!start || *index < *start)) start = index;
        }
    }
    if (!start) throw Error("cannot read '" + pattern + "': no files match the pattern");
    if (firstNumber) *firstNumber = *start;

    std::vector<std::string> frames;
    for (int i = *start; exists(formatSequencePath(pattern, i)); ++i) frames.push_back(formatSequencePath(pattern, i));
    return frames;
}

std::vector<std::string> listFolderImages(const std::string& folder) {
    std::error_code ec;
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
        const std::string name = entry.path().filename().string();
        std::error_code e;
        if (name.empty() || name[0] == '.' || !entry.is_regular_file(e) || !isImagePath(name)) continue;
        names.push_back(name);
    }
    if (ec) throw Error("cannot read '" + folder + "': " + ec.message());
    if (names.empty()) throw Error("cannot read '" + folder + "': the folder holds no images");
    std::sort(names.begin(), names.end(), naturalLess);
    std::vector<std::string> paths;
    for (const auto& n : names) paths.push_back((fs::path(folder) / n).string());
    return paths;
}

}  // namespace impasto
