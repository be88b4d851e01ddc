// The sound of a painted video comes from its input, copied over with the ffmpeg program after the
// frames are written (OpenCV's VideoWriter writes pictures only).
#pragma once

#include <optional>
#include <string>

namespace impasto {

// Whether the file could lend a painted video its sound: one FFmpeg can demux, not an image, a folder
// or a pattern.
bool couldLendAudio(const std::string& path);

// Whether the file has at least one audio stream, asked of ffprobe; nullopt when ffprobe is not installed.
// A file ffprobe cannot read counts as having none.
std::optional<bool> probeHasAudio(const std::string& path);

// Writes `outputPath`: the video stream of `videoPath` (copied, not re-encoded), `seconds` long, with
// the first audio stream of `audioPath`, re-encoded to a codec the container accepts and cut at the
// pictures' end; a sound track shorter than the pictures ends early and takes no frame with it.
// Returns "" on success, otherwise one line saying why (ffmpeg missing, or its first error line).
std::string muxAudio(const std::string& videoPath, const std::string& audioPath, const std::string& outputPath,
                     double seconds);

}  // namespace impasto
