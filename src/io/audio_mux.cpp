#include "io/audio_mux.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include "io/image_io.hpp"
#include "io/stream_probe.hpp"
#include "io/video_io.hpp"
#include "io/subprocess.hpp"

namespace impasto {

bool couldLendAudio(const std::string& path) {
    std::error_code ec;
    return !path.empty() && !isSequencePattern(path) && std::filesystem::is_regular_file(path, ec) &&
           !(isImagePath(path) && !isVideoPath(path));
}

namespace {

std::string firstLine(const std::string& text) {
    const size_t start = text.find_first_not_of(" \r\n\t");
    if (start == std::string::npos) return "";
    const size_t end = text.find_first_of("\r\n", start);
    return text.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

// Each container takes only some audio codecs: WebM wants Opus, AVI is safest with plain PCM,
// the MPEG-4 family and Matroska take AAC.
std::string audioCodecFor(const std::string& outputPath) {
    std::string ext = std::filesystem::path(outputPath).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext == ".webm") return "libopus";
    if (ext == ".avi") return "pcm_s16le";
    return "aac";
}

}  // namespace

std::optional<bool> probeHasAudio(const std::string& path) {
    if (findProgram("ffprobe").empty()) return std::nullopt;
    const std::optional<StreamProbe> probe = probeStreams(path);
    return probe && probe->hasAudio;
}

std::string muxAudio(const std::string& videoPath, const std::string& audioPath, const std::string& outputPath,
                     double seconds) {
    if (findProgram("ffmpeg").empty()) return "ffmpeg is not installed";
    // "1:a:0?" makes a missing audio stream not an error. -t, not -shortest, ends the file with the
    // pictures (when the painting stopped early, --frames, or the sound runs past them): -shortest
    // would also cut the pictures at the end of a shorter sound track.
    char duration[32];
    std::snprintf(duration, sizeof duration, "%.6f", seconds);
    const ProgramResult r = runProgram({"ffmpeg", "-nostdin", "-v", "error", "-y", "-i", videoPath, "-i", audioPath,
                                        "-map", "0:v:0", "-map", "1:a:0?", "-c:v", "copy", "-c:a",
                                        audioCodecFor(outputPath), "-t", duration, outputPath});
    if (r.exitCode == 0) return "";
    const std::string why = firstLine(r.err);
    return "ffmpeg failed (exit " + std::to_string(r.exitCode) + ")" + (why.empty() ? "" : ": " + why);
}

}  // namespace impasto
