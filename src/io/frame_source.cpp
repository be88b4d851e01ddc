#include "io/frame_source.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>
#include <vector>

#include "base/error.hpp"
#include "io/image_io.hpp"
#include "io/image_sequence.hpp"
#include "io/media_backend.hpp"

namespace impasto {
namespace fs = std::filesystem;

namespace {

std::string sizeText(const cv::Size& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

// A list of image files read one by one: a pattern, a folder, or a single still.
class ImageListSource final : public FrameSource {
public:
    ImageListSource(std::string name, std::vector<std::string> files) : files_(std::move(files)) {
        info_.path = std::move(name);
        info_.frameCount = int(files_.size());
        pending_ = readImageRgb8(files_.front());  // fail now, not frames later, if the first is unreadable
        info_.width = pending_.cols;
        info_.height = pending_.rows;
    }

    VideoInfo info() const override { return info_; }

    bool read(cv::Mat& rgb8) override {
        if (size_t(framesRead_) >= files_.size()) return false;
        cv::Mat frame;
        if (!pending_.empty()) {
            frame = pending_;
            pending_.release();
        } else if (wide_) {
            frame = readImageWide(files_[size_t(framesRead_)]);
            if (frame.empty()) readImageRgb8(files_[size_t(framesRead_)]).convertTo(frame, CV_32F);
        } else {
            frame = readImageRgb8(files_[size_t(framesRead_)]);
        }
        if (frame.size() != cv::Size(info_.width, info_.height))
            throw Error("frame " + std::to_string(framesRead_) + " of '" + info_.path + "' ('" +
                        files_[size_t(framesRead_)] + "') is " + sizeText(frame.size()) + ", expected " +
                        sizeText({info_.width, info_.height}));
        rgb8 = frame;
        ++framesRead_;
        return true;
    }

    bool readAtFullDepth() override {
        if (wide_) return true;
        if (size_t(framesRead_) >= files_.size()) return false;
        cv::Mat wide = readImageWide(files_[size_t(framesRead_)]);
        if (wide.empty()) return false;
        wide_ = true;
        pending_ = wide;
        return true;
    }

    int skip(int n) override {
        const int skipped = std::max(0, std::min(n, int(files_.size()) - framesRead_));
        if (skipped > 0) pending_.release();
        framesRead_ += skipped;
        return skipped;
    }

private:
    VideoInfo info_;
    std::vector<std::string> files_;
    cv::Mat pending_;
    bool wide_ = false;
};

}  // namespace

int FrameSource::skip(int n) {
    cv::Mat scratch;
    int skipped = 0;
    while (skipped < n && read(scratch)) ++skipped;
    return skipped;
}

std::unique_ptr<FrameSource> FrameSource::open(const std::string& path) {
    if (isSequencePattern(path)) return std::make_unique<ImageListSource>(path, listSequenceFrames(path));
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (!fs::exists(status)) throw Error("cannot read '" + path + "': no such file or folder");
    if (fs::is_directory(status)) return std::make_unique<ImageListSource>(path, listFolderImages(path));
    if (isImagePath(path) && !isVideoPath(path))
        return std::make_unique<ImageListSource>(path, std::vector<std::string>{path});
    // An extension that names no format (or none at all): a still image is told by its content first, since
    // FFmpeg opens a PNG as well ("png_pipe") but with a made-up frame count, so a still was refused as a clip.
    if (!isVideoPath(path) && !isImagePath(path) && isImageFile(path))
        return std::make_unique<ImageListSource>(path, std::vector<std::string>{path});
    // Videos, and files whose extension says nothing: FFmpeg recognises containers by their content.
    return mediaBackend().openVideoFile(path);
}

}  // namespace impasto
