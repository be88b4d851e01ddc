// What the media module (libimpasto_media.so) implements: the OpenImageIO stills and the OpenCV/FFmpeg
// video reader and writer, reached from outside only through its MediaBackend (io/media_backend.hpp).
#pragma once

#include <memory>
#include <string>

#include <opencv2/core/mat.hpp>

#include "io/frame_sink.hpp"
#include "io/frame_source.hpp"
#include "io/video_info.hpp"

namespace impasto::media {

// As image_io.hpp's functions of the same names, for any format OpenImageIO knows, after image_io's
// checks: readImageRgb8 of the path, writeImageAtomic of the image and the output path.
cv::Mat readImageRgb8(const std::string& path);
cv::Mat readImageWide(const std::string& path);
void writeImageAtomic(const std::string& path, const cv::Mat& image);
void writeWideImageAtomic(const std::string& path, const cv::Mat& image);
void checkImageOutputFormat(const std::string& path);
bool isImagePath(const std::string& path);
bool isImageFile(const std::string& path);

// FrameSource::open's video files and FrameSink::create's video targets.
std::unique_ptr<FrameSource> openVideoFile(const std::string& path);
std::unique_ptr<FrameSink> createVideoSink(const std::string& path, const VideoInfo& info, const std::string& audioFrom);

}  // namespace impasto::media
