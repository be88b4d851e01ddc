// The formats that need OpenImageIO (stills other than plain PNG and JPEG) or OpenCV's FFmpeg video
// I/O live in a module of their own, libimpasto_media.so (src/io/media/), loaded the first time an
// input or output needs one: a process that paints a PNG or JPEG still never loads the ~260 libraries
// those bring, which take it most of a quarter of a second to bind. The functions of image_io.hpp,
// FrameSource and FrameSink call through here; nothing else should.
#pragma once

#include <memory>
#include <string>

#include <opencv2/core/mat.hpp>

#include "io/frame_sink.hpp"
#include "io/frame_source.hpp"
#include "io/video_info.hpp"

namespace impasto {

// What the module does, as image_io.hpp, FrameSource::open and FrameSink::create promise it.
struct MediaBackend {
    cv::Mat (*readImageRgb8)(const std::string& path);
    cv::Mat (*readImageWide)(const std::string& path);
    void (*writeImageAtomic)(const std::string& path, const cv::Mat& image);
    void (*writeWideImageAtomic)(const std::string& path, const cv::Mat& image);
    void (*checkImageOutputFormat)(const std::string& path);  // UsageError for a format it cannot write
    bool (*isImagePath)(const std::string& path);
    bool (*isImageFile)(const std::string& path);
    std::unique_ptr<FrameSource> (*openVideoFile)(const std::string& path);
    std::unique_ptr<FrameSink> (*createVideoSink)(const std::string& path, const VideoInfo& info,
                                                  const std::string& audioFrom);
};

// The module's one exported symbol; the version in its name changes with MediaBackend.
#define IMPASTO_MEDIA_ENTRY "impasto_media_backend_v2"

// The module, loaded on the first call (once, thread-safe) from beside the executable, from
// ../lib/impasto/ beside it, or from the build tree it was built in. Throws Error naming where it
// looked when none loads; it stays loaded until the process ends.
const MediaBackend& mediaBackend();

}  // namespace impasto
