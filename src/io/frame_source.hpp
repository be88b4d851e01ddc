// Reads a clip frame by frame as 8-bit RGB, whatever holds it: a video file (OpenCV with its FFmpeg
// backend), a printf pattern of numbered images, a folder of images, or a single still image.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core/mat.hpp>

#include "io/video_info.hpp"

namespace impasto {

class FrameSource {
public:
    // Picks the reader from the path:
    // - a printf pattern (isSequencePattern): frames pattern(s), pattern(s+1) ... up to the first missing
    //   number; s is 0 or 1, whichever exists, else the smallest number found in the folder;
    // - a folder: its image files (isImagePath; hidden files skipped) in natural name order (f2 before f10);
    // - a video (isVideoPath, or any file that is not an image) through cv::VideoCapture and CAP_FFMPEG;
    // - an image: one frame.
    // The first frame is decoded here, so a file that is no video, or a video without frames, fails now:
    // Error "cannot read 'x.mp4': not a video OpenCV/FFmpeg can open", "... : the video has no frames",
    // "... : no such file or folder", "... : the folder holds no images", "... : no files match the pattern".
    static std::unique_ptr<FrameSource> open(const std::string& path);

    virtual ~FrameSource() = default;
    FrameSource(const FrameSource&) = delete;
    FrameSource& operator=(const FrameSource&) = delete;

    // Size (of the first frame), fps (25 for images), frame count (-1 when a video does not say; its video
    // stream's own where ffprobe can read it, else OpenCV's estimate).
    virtual VideoInfo info() const = 0;

    // The next frame as CV_8UC3 in RGB order; false at the end.
    // Images: a frame whose size differs from the first throws Error
    //   "frame 12 of 'dir' ('dir/f_00012.png') is 640x480, expected 320x240", and an unreadable file throws
    //   readImageRgb8's error.
    // Videos never throw for damaged data: a truncated or corrupt stream simply ends (read() returns false)
    //   at the first frame FFmpeg cannot decode; endedEarly() and damage() then tell it from a clean end. A
    //   caller keeps what it made of the frames before. (An MP4 cut short loses its index, which sits at the
    //   end, so it fails in open() instead; a frame size that changes mid-stream throws, as for images.)
    virtual bool read(cv::Mat& rgb8) = 0;

    // Stills and image sequences: when the next frame's file holds more than 8 bits per channel, every
    // later read() hands out its frames at their depth (readImageWide: CV_32FC3 RGB on 0..255; a file of
    // 8 bits among them as its bytes in floats) and this returns true. Videos (8-bit) return false.
    virtual bool readAtFullDepth() { return false; }

    // Passes over the next n frames without handing them out (they count in framesRead()); returns how
    // many there were, fewer at the end of the clip. A sequence only counts its files; a video decodes them.
    virtual int skip(int n);

    int framesRead() const { return framesRead_; }

    // After read() returned false: the video stopped more than a frame or two short of the count its
    // video stream states (a truncated or corrupt file). Never from OpenCV's estimate alone where the
    // file states its own count.
    virtual bool endedEarly() const { return false; }

    // The decoder's first complaint while reading (FFmpeg's "overread 8", "File ended prematurely"), or ""
    // for a video read cleanly. Damage FFmpeg concealed leaves this set though every frame came.
    virtual std::string damage() const { return ""; }

protected:
    FrameSource() = default;
    int framesRead_ = 0;
};

}  // namespace impasto
