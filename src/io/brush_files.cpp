#include "io/brush_files.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <system_error>

#include "base/error.hpp"
#include "io/png_jpeg.hpp"

namespace impasto {
namespace {

namespace fs = std::filesystem;

bool endsWith(const std::string& s, const std::string& tail) {
    return s.size() > tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::vector<uint8_t> bytesOf(const cv::Mat& m) {
    cv::Mat c = m.isContinuous() ? m : m.clone();
    return std::vector<uint8_t>(c.data, c.data + c.total() * c.elemSize());
}

cv::Mat readGrey(const fs::path& path, const char* what) {
    cv::Mat m = readPngChannels(path.string());
    if (m.channels() != 1)
        throw Error("brush " + std::string(what) + " '" + path.string() + "' has " + std::to_string(m.channels()) +
                    " channels: it must be grey (1 channel)");
    return m;
}

}  // namespace

std::vector<UserBrush> readBrushDir(const std::string& dir) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw Error("cannot read --brush-dir '" + dir + "': no such folder");
    // name -> its files: alpha, height, texture.
    struct Files {
        fs::path alpha, height, texture;
    };
    std::map<std::string, Files> found;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
        const std::string file = e.path().filename().string();
        if (!endsWith(file, ".png")) continue;
        const std::string stem = file.substr(0, file.size() - 4);
        if (endsWith(stem, "_alpha")) found[stem.substr(0, stem.size() - 6)].alpha = e.path();
        else if (endsWith(stem, "_height")) found[stem.substr(0, stem.size() - 7)].height = e.path();
        else found[stem].texture = e.path();
    }
    if (ec) throw Error("cannot read --brush-dir '" + dir + "': " + ec.message());
    std::vector<UserBrush> brushes;
    for (const auto& [name, files] : found) {
        if (!files.texture.empty() && (!files.alpha.empty() || !files.height.empty()))
            throw Error("brush '" + name + "' in '" + dir + "' is both a texture (" + name + ".png) and a pair (" + name +
                        "_alpha.png, " + name + "_height.png): keep one");
        UserBrush b;
        b.name = name;
        if (!files.texture.empty()) {
            cv::Mat m = readPngChannels(files.texture.string());
            if (m.channels() != 4)
                throw Error("brush texture '" + files.texture.string() + "' has " + std::to_string(m.channels()) +
                            " channels: it must be RGBA (4 channels); a grey brush is a NAME_alpha.png + "
                            "NAME_height.png pair");
            b.width = m.cols;
            b.height = m.rows;
            b.rgba = bytesOf(m);
        } else {
            if (files.alpha.empty())
                throw Error("brush '" + name + "' in '" + dir + "' has " + files.height.filename().string() + " but no " +
                            name + "_alpha.png");
            if (files.height.empty())
                throw Error("brush '" + name + "' in '" + dir + "' has " + files.alpha.filename().string() + " but no " +
                            name + "_height.png");
            cv::Mat alpha = readGrey(files.alpha, "alpha mask"), height = readGrey(files.height, "height map");
            if (alpha.size() != height.size())
                throw Error("brush '" + name + "' in '" + dir + "': its alpha mask is " + std::to_string(alpha.cols) + "x" +
                            std::to_string(alpha.rows) + " and its height map " + std::to_string(height.cols) + "x" +
                            std::to_string(height.rows) + ": they must be the same size");
            b.width = alpha.cols;
            b.height = alpha.rows;
            b.alpha = bytesOf(alpha);
            b.relief = bytesOf(height);
        }
        brushes.push_back(std::move(b));
    }
    if (brushes.empty())
        throw Error("no brushes in --brush-dir '" + dir + "': expected NAME_alpha.png + NAME_height.png pairs or NAME.png "
                    "RGBA textures");
    return brushes;
}

}  // namespace impasto
