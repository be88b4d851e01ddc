// A video file written through cv::VideoWriter (FFmpeg backend), atomically, with the sound of another file.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <system_error>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "base/error.hpp"
#include "io/atomic_file.hpp"
#include "io/audio_mux.hpp"
#include "io/media/media_formats.hpp"
#include "io/muted_stderr.hpp"
#include "io/video_io.hpp"

namespace impasto::media {
namespace fs = std::filesystem;

namespace {

std::string sizeText(const cv::Size& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

// In order of preference: H.264 where the build has an encoder for it, then what every build has.
std::vector<std::string> codecsFor(const std::string& path) {
    const std::string ext = lowerExtension(path);
    if (ext == "avi") return {"MJPG"};
    if (ext == "mkv") return {"avc1", "XVID"};
    if (ext == "webm") return {"VP90", "VP80"};
    return {"avc1", "mp4v"};  // mp4 mov m4v
}

// Frames arrive in any 8-bit layout the painter produces; the encoders want BGR.
cv::Mat toBgr(const cv::Mat& rgb8, const std::string& path, int index) {
    if (rgb8.empty() || rgb8.depth() != CV_8U ||
        (rgb8.channels() != 1 && rgb8.channels() != 3 && rgb8.channels() != 4))
        throw Error("cannot write frame " + std::to_string(index) + " of '" + path +
                    "': expected an 8-bit grey, RGB or RGBA image");
    cv::Mat bgr;
    const int code = rgb8.channels() == 1 ? cv::COLOR_GRAY2BGR
                     : rgb8.channels() == 4 ? cv::COLOR_RGBA2BGR
                                            : cv::COLOR_RGB2BGR;
    cv::cvtColor(rgb8, bgr, code);
    return bgr;
}


class VideoFileSink final : public FrameSink {
public:
    VideoFileSink(const std::string& path, const VideoInfo& info, std::string audioFrom)
        : file_(path), audioFrom_(std::move(audioFrom)), fps_(info.fps > 0 ? info.fps : 25.0) {
        if (info.width > 0 && info.height > 0) openWriter({info.width, info.height});
    }

    ~VideoFileSink() override {
        // Close the stream before ~AtomicFile removes the file it writes to.
        if (writer_.isOpened()) writer_.release();
    }

    void write(const cv::Mat& rgb8) override {
        if (finished_) throw Error("cannot write '" + file_.targetPath() + "': the video is already finished");
        const cv::Mat bgr = toBgr(rgb8, file_.targetPath(), framesWritten_);
        if (!writer_.isOpened()) openWriter(bgr.size());
        // VideoWriter drops frames of another size without a word; a short video would be the only sign.
        if (bgr.size() != size_)
            throw Error("cannot write frame " + std::to_string(framesWritten_) + " of '" + file_.targetPath() +
                        "': it is " + sizeText(bgr.size()) + ", expected " + sizeText(size_));
        writer_.write(bgr);
        ++framesWritten_;
    }

    void finish() override {
        const std::string& target = file_.targetPath();
        if (finished_) return;
        finished_ = true;
        if (writer_.isOpened()) writer_.release();
        if (framesWritten_ == 0) {
            file_.discard();
            throw Error("cannot write '" + target + "': no frames were written");
        }
        std::error_code ec;
        if (fs::file_size(file_.tempPath(), ec) == 0 || ec) {
            file_.discard();
            throw Error("cannot write '" + target + "': the " + codec_ + " encoder produced no data");
        }
        if (couldLendAudio(audioFrom_) && addAudio()) return;
        file_.commit();
    }

private:
    void openWriter(cv::Size size) {
        const std::vector<std::string> codecs = codecsFor(file_.targetPath());
        for (const std::string& c : codecs) {
            bool opened = false;
            try {
                MutedStderr muted;  // a missing encoder makes FFmpeg and OpenCV print before we fall back
                opened = writer_.open(file_.tempPath(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc(c[0], c[1], c[2], c[3]),
                                      fps_, size, true) &&
                         writer_.isOpened();
            } catch (const cv::Exception&) {
                opened = false;
            }
            if (opened) {
                codec_ = c;
                size_ = size;
                return;
            }
            std::error_code ec;
            fs::remove(file_.tempPath(), ec);  // a failed attempt may leave a header behind
        }
        std::string tried;
        for (const auto& c : codecs) tried += (tried.empty() ? "" : ", ") + c;
        throw Error("cannot write '" + file_.targetPath() + "': this OpenCV/FFmpeg cannot encode " +
                    sizeText(size) + " video with any of " + tried);
    }

    // True when the target now holds the video with sound; otherwise warning_ says why not.
    bool addAudio() {
        const std::string& target = file_.targetPath();
        const std::optional<bool> hasAudio = probeHasAudio(audioFrom_);
        if (!hasAudio) {
            warning_ = "ffprobe is not installed: '" + target + "' is written without the sound of '" + audioFrom_ + "'";
            return false;
        }
        if (!*hasAudio) return false;
        AtomicFile withSound(target);
        const std::string failure =
            muxAudio(file_.tempPath(), audioFrom_, withSound.tempPath(), double(framesWritten_) / fps_);
        if (!failure.empty()) {
            warning_ = "'" + target + "' is written without the sound of '" + audioFrom_ + "': " + failure;
            return false;
        }
        withSound.commit();
        file_.discard();
        return true;
    }

    AtomicFile file_;  // declared before writer_: destroyed after it
    cv::VideoWriter writer_;
    std::string audioFrom_;
    double fps_;
    cv::Size size_;
    bool finished_ = false;
};

}  // namespace

std::unique_ptr<FrameSink> createVideoSink(const std::string& path, const VideoInfo& info, const std::string& audioFrom) {
    return std::make_unique<VideoFileSink>(path, info, audioFrom);
}

}  // namespace impasto::media
