// Writes a clip frame by frame: a video file through cv::VideoWriter (FFmpeg backend), atomically and with
// the sound of another file when ffmpeg is installed, or an image sequence named by a printf pattern.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core/mat.hpp>

#include "io/video_info.hpp"

namespace impasto {

class FrameSink {
public:
    // path: a video (mp4 m4v mov avi mkv webm) or a pattern such as out/f_%05d.png (frames numbered from
    // firstNumber).
    // info: fps for a video (<= 0 means 25); width/height when known, else the first frame decides.
    // audioFrom: a video whose first audio stream finish() copies into a video target (re-encoded to AAC;
    //   Opus for webm, PCM for avi). No sound there, or a non-video file, means a silent output.
    // Video codecs, the first one this OpenCV/FFmpeg can open wins: mp4/mov/m4v 'avc1' (H.264) then 'mp4v';
    // avi 'MJPG'; mkv 'avc1' then 'XVID'; webm 'VP90' then 'VP80'.
    // An odd width or height loses its last column or row: OpenCV's FFmpeg writer makes both even for the
    // 4:2:0 encoders (a pattern keeps every pixel).
    // firstNumber: the number in a pattern's first file name, so that a range of a clip keeps the frames'
    //   numbers in the whole clip (paint --range); a video ignores it.
    // Checks the path first (checkVideoOutputPath); Error when no codec can be opened.
    static std::unique_ptr<FrameSink> create(const std::string& path, const VideoInfo& info,
                                             const std::string& audioFrom = "", int firstNumber = 0);

    virtual ~FrameSink() = default;
    FrameSink(const FrameSink&) = delete;
    FrameSink& operator=(const FrameSink&) = delete;

    // CV_8UC3 RGB (CV_8UC4 RGBA has its alpha dropped, CV_8UC1 grey is replicated); every frame the size of
    // the first, otherwise Error naming the frame. A pattern also takes CV_32FC3 RGB in 0..1, written at
    // its format's depth (writeWideImageAtomic).
    virtual void write(const cv::Mat& rgb8) = 0;

    // Video: closes the stream, adds the sound, renames the temporary over the target. Until then the target
    // is untouched, and a sink destroyed without finish() removes its temporary. A pattern's frames are each
    // written atomically as they come and stay when the sink is destroyed early.
    // Error (nothing created) when no frame was written.
    virtual void finish() = 0;

    int framesWritten() const { return framesWritten_; }
    // After finish(): one line for the user when the sound could not be kept (ffmpeg/ffprobe missing or
    // failing, or a pattern target); "" otherwise.
    const std::string& warning() const { return warning_; }
    // The FourCC the video was encoded with ("avc1", "mp4v" ...); "" for a pattern or before the first frame.
    const std::string& codec() const { return codec_; }

protected:
    FrameSink() = default;
    int framesWritten_ = 0;
    std::string warning_;
    std::string codec_;
};

}  // namespace impasto
