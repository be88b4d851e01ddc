#include "io/media/media_formats.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <system_error>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "base/error.hpp"
#include "io/ffmpeg_log.hpp"
#include "io/muted_stderr.hpp"
#include "io/stream_probe.hpp"

namespace impasto {
namespace {

std::string sizeText(const cv::Size& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

class VideoFileSource final : public FrameSource {
public:
    explicit VideoFileSource(const std::string& path) {
        info_.path = path;
        const std::string notAVideo = "cannot read '" + path + "': not a video OpenCV/FFmpeg can open";
        std::error_code ec;
        if (std::filesystem::file_size(path, ec) == 0 && !ec) throw Error(notAVideo + " (the file is empty)");
        try {
            MutedStderr muted;  // FFmpeg's "moov atom not found" and the like say less than our one line
            ffmpeg_log::install();
            if (!capture_.open(path, cv::CAP_FFMPEG) || !capture_.isOpened()) throw Error(notAVideo);
            // Opening sets OpenCV's FFmpeg up the first time, which may set its own log: take it back,
            // and judge the stream by what is said from its first frame on.
            ffmpeg_log::install();
            logMark_ = ffmpeg_log::mark();
            if (!capture_.read(pending_) || pending_.empty())
                throw Error("cannot read '" + path + "': the video has no frames");
        } catch (const cv::Exception& e) {
            throw Error(notAVideo + " (" + e.err + ")");
        }
        info_.width = pending_.cols;  // the decoded size, which already has any rotation metadata applied
        info_.height = pending_.rows;
        const double fps = capture_.get(cv::CAP_PROP_FPS);
        // Some streams report 0, NaN or a timebase such as 90000 instead of a frame rate.
        if (std::isfinite(fps) && fps > 0.5 && fps < 1000) info_.fps = fps;
        // The video stream's own count where the file states one; OpenCV's count, which may be an
        // estimate from the longest stream, only when ffprobe cannot say.
        const std::optional<StreamProbe> probe = probeStreams(path);
        info_.hasAudio = probe && probe->hasAudio;
        if (probe && probe->videoFrames) {
            info_.frameCount = *probe->videoFrames;
        } else if (probe && probe->videoSeconds) {
            info_.frameCount = std::max(1, int(std::lround(*probe->videoSeconds * info_.fps)));
        } else {
            const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
            if (std::isfinite(count) && count >= 1) info_.frameCount = int(std::lround(count));
        }
    }

    VideoInfo info() const override { return info_; }

    bool read(cv::Mat& rgb8) override {
        cv::Mat bgr;
        if (!pending_.empty()) {
            bgr = pending_;
            pending_.release();
        } else {
            if (ended_) return false;
            bool ok = false;
            try {
                ok = capture_.read(bgr) && !bgr.empty();
            } catch (const cv::Exception& e) {
                ok = false;
                if (damage_.empty()) damage_ = e.err;
            }
            // FFmpeg reports errors only for a damaged packet or a file that ends mid-way; a sound file
            // stays quiet. A decoder thread may report a frame's damage a few reads later.
            if (damage_.empty()) damage_ = ffmpeg_log::firstSince(logMark_);
            if (!ok) {
                ended_ = true;
                capture_.release();
                return false;
            }
        }
        if (bgr.size() != cv::Size(info_.width, info_.height))
            throw Error("frame " + std::to_string(framesRead_) + " of '" + info_.path + "' is " + sizeText(bgr.size()) +
                        ", expected " + sizeText({info_.width, info_.height}));
        switch (bgr.channels()) {
            case 1: cv::cvtColor(bgr, rgb8, cv::COLOR_GRAY2RGB); break;
            case 4: cv::cvtColor(bgr, rgb8, cv::COLOR_BGRA2RGB); break;
            default: cv::cvtColor(bgr, rgb8, cv::COLOR_BGR2RGB); break;
        }
        if (rgb8.depth() != CV_8U) rgb8.convertTo(rgb8, CV_8U);
        ++framesRead_;
        return true;
    }

    // A stated count is rounded, and some muxers count one frame more than they write: two frames of slack.
    bool endedEarly() const override {
        return ended_ && info_.frameCount > 0 && framesRead_ + kCountSlack < info_.frameCount;
    }

    std::string damage() const override { return damage_; }

private:
    VideoInfo info_;
    cv::VideoCapture capture_;
    cv::Mat pending_;  // the first frame, decoded at open to prove the file is a video
    bool ended_ = false;
    std::string damage_;
    uint64_t logMark_ = 0;
    static constexpr int kCountSlack = 2;
};

}  // namespace

namespace media {

std::unique_ptr<FrameSource> openVideoFile(const std::string& path) { return std::make_unique<VideoFileSource>(path); }

}  // namespace media

}  // namespace impasto
