#include "io/stroke_dump.hpp"

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "impasto/error.hpp"
#include "io/atomic_file.hpp"

namespace impasto {

std::string strokeDumpPath(const std::string& dir, int frameIndex) {
    char name[32];
    std::snprintf(name, sizeof name, "strokes_%05d.csv", frameIndex);
    return (std::filesystem::path(dir) / name).string();
}

void prepareStrokeDumpDir(const std::string& dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
        throw UsageError("--dump-strokes '" + dir + "' is a file, not a folder");
    fs::create_directories(dir, ec);
    if (ec) throw Error("cannot create the stroke dump folder '" + dir + "': " + ec.message());
}

void writeStrokeDump(const std::string& dir, int frameIndex, const std::vector<Stroke>& strokes) {
    std::string text = "id,layer,x,y\n";
    text.reserve(strokes.size() * 24 + text.size());
    char line[96];
    for (const Stroke& s : strokes) {
        if (s.controlPoints.empty()) continue;
        std::snprintf(line, sizeof line, "%u,%d,%.3f,%.3f\n", s.id, s.layer, double(s.controlPoints[0].x),
                      double(s.controlPoints[0].y));
        text += line;
    }
    writeTextAtomic(strokeDumpPath(dir, frameIndex), text);
}

}  // namespace impasto
