#include "io/image_io.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <system_error>

#include "base/error.hpp"
#include "io/atomic_file.hpp"
#include "io/media_backend.hpp"
#include "io/png_jpeg.hpp"
#include "io/video_info.hpp"

namespace impasto {
namespace fs = std::filesystem;

namespace {

bool isPngOrJpegName(const std::string& ext) { return ext == "png" || ext == "jpg" || ext == "jpeg"; }


// What every reader checks first, for one clear reason.
void readImageRgb8Checks(const std::string& path) {
    auto failure = [&](const std::string& why) { return Error("cannot read '" + path + "': " + why); };
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (!fs::exists(status)) throw failure("no such file");
    if (fs::is_directory(status)) throw failure("it is a folder, not an image");
    if (fs::file_size(path, ec) == 0 && !ec) throw failure("the file is empty");
}

}  // namespace

cv::Mat readImageRgb8(const std::string& path) {
    readImageRgb8Checks(path);
    if (std::optional<cv::Mat> common = readPngOrJpegRgb8(path)) return std::move(*common);
    return mediaBackend().readImageRgb8(path);
}

cv::Mat readImageWide(const std::string& path) {
    if (const int bits = pngOrJpegBitDepth(path); bits > 0 && bits <= 8) return {};
    readImageRgb8Checks(path);
    return mediaBackend().readImageWide(path);
}

ImageDepth wideOutputDepth(const std::string& path) {
    const std::string ext = lowerExtension(path);
    if (ext == "png" || ext == "tif" || ext == "tiff") return ImageDepth::Sixteen;
    if (ext == "exr" || ext == "hdr") return ImageDepth::Float;
    return ImageDepth::Eight;
}

void writeWideImageAtomic(const std::string& path, const cv::Mat& image) {
    if (image.empty()) throw Error("cannot write '" + path + "': the image is empty");
    if (image.depth() != CV_32F || (image.channels() != 3 && image.channels() != 4))
        throw Error("cannot write '" + path + "': expected a float RGB or RGBA image");
    if (wideOutputDepth(path) == ImageDepth::Eight)
        throw UsageError("cannot write '" + path + "' at more than 8 bits: its format holds 8 (write .png, .tif or .exr)");
    checkImageOutputPath(path);
    mediaBackend().writeWideImageAtomic(path, image);
}

void checkImageOutputPath(const std::string& path) {
    const std::string ext = fs::path(path).extension().string();
    if (ext.empty()) throw UsageError("output '" + path + "' has no extension, so its image format is unknown");
    if (lowerExtension(path) != "png") mediaBackend().checkImageOutputFormat(path);
    checkWritableTarget(path);
}

void writeImageAtomic(const std::string& path, const cv::Mat& image) {
    if (image.empty()) throw Error("cannot write '" + path + "': the image is empty");
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
        throw Error("cannot write '" + path + "': expected an 8-bit grey, RGB or RGBA image");
    checkImageOutputPath(path);
    if (lowerExtension(path) != "png") return mediaBackend().writeImageAtomic(path, image);
    AtomicFile file(path);
    try {
        writePng8(file.tempPath(), image, path);
    } catch (...) {
        file.discard();
        throw;
    }
    file.commit();
}

bool isImagePath(const std::string& path) {
    return isPngOrJpegName(lowerExtension(path)) || mediaBackend().isImagePath(path);
}

bool isImageFile(const std::string& path) {
    if (hasPngOrJpegSignature(path)) return true;
    return mediaBackend().isImageFile(path);
}

}  // namespace impasto
