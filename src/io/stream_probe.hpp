// What a video file says of its own streams, asked of ffprobe: OpenCV reports one frame count, which
// for containers without a per-stream count (Matroska, WebM) it estimates from the longest stream, the
// sound track included.
#pragma once

#include <optional>
#include <string>

namespace impasto {

struct StreamProbe {
    bool hasAudio = false;
    // The first video stream's own count of frames (its header's nb_frames), else its own duration in
    // seconds (the stream's duration, or Matroska's per-stream DURATION tag); unset when it states neither.
    std::optional<int> videoFrames;
    std::optional<double> videoSeconds;
};

// nullopt when ffprobe is not installed or cannot read the file.
std::optional<StreamProbe> probeStreams(const std::string& path);

}  // namespace impasto
