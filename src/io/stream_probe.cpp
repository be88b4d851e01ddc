#include "io/stream_probe.hpp"

#include <cstdio>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "io/subprocess.hpp"

namespace impasto {
namespace {

// ffprobe writes its numbers as strings: "31", "1.240000", or "N/A".
std::optional<double> number(const nlohmann::json& j, const char* key) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_string()) return std::nullopt;
    const std::string s = j[key].get<std::string>();
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || !(v > 0)) return std::nullopt;
    return v;
}

// Matroska's "HH:MM:SS.fraction".
std::optional<double> clockSeconds(const nlohmann::json& tags) {
    if (!tags.is_object() || !tags.contains("DURATION") || !tags["DURATION"].is_string()) return std::nullopt;
    int h = 0, m = 0;
    double s = 0;
    if (std::sscanf(tags["DURATION"].get<std::string>().c_str(), "%d:%d:%lf", &h, &m, &s) != 3) return std::nullopt;
    const double total = h * 3600.0 + m * 60.0 + s;
    return total > 0 ? std::optional<double>(total) : std::nullopt;
}

}  // namespace

std::optional<StreamProbe> probeStreams(const std::string& path) {
    if (findProgram("ffprobe").empty()) return std::nullopt;
    const ProgramResult r = runProgram({"ffprobe", "-v", "error", "-show_entries",
                                        "stream=codec_type,nb_frames,duration:stream_tags=DURATION", "-of", "json", path});
    if (r.exitCode != 0) return std::nullopt;
    const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
    if (j.is_discarded() || !j.contains("streams") || !j["streams"].is_array()) return std::nullopt;
    StreamProbe probe;
    bool video = false;
    for (const nlohmann::json& s : j["streams"]) {
        const std::string type = s.value("codec_type", "");
        if (type == "audio") probe.hasAudio = true;
        if (type != "video" || video) continue;
        video = true;
        if (const auto n = number(s, "nb_frames")) probe.videoFrames = int(*n + 0.5);
        probe.videoSeconds = number(s, "duration");
        if (!probe.videoSeconds && s.contains("tags")) probe.videoSeconds = clockSeconds(s["tags"]);
    }
    return probe;
}

}  // namespace impasto
