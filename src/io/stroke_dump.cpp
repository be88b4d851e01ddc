#include "io/stroke_dump.hpp"

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "base/error.hpp"
#include "io/atomic_file.hpp"

namespace impasto {

std::string strokeDumpPath(const std::string& dir, int frameIndex) {
    char name[32];
    std::snprintf(name, sizeof name, "strokes_%05d.csv", frameIndex);
    return (std::filesystem::path(dir) / name).string();
}

namespace {

template <class Strokes, class Row>
void writeRows(const std::string& dir, int frameIndex, const Strokes& strokes, Row row) {
    std::string text = "id,layer,x,y\n";
    text.reserve(strokes.size() * 24 + text.size());
    char line[96];
    for (const auto& s : strokes) {
        uint32_t id;
        int layer;
        glm::vec2 p;
        if (!row(s, id, layer, p)) continue;
        std::snprintf(line, sizeof line, "%u,%d,%.3f,%.3f\n", id, layer, double(p.x), double(p.y));
        text += line;
    }
    writeTextAtomic(strokeDumpPath(dir, frameIndex), text);
}

}  // namespace

std::string strokeShapesPath(const std::string& dir, int frameIndex) {
    char name[32];
    std::snprintf(name, sizeof name, "shapes_%05d.csv", frameIndex);
    return (std::filesystem::path(dir) / name).string();
}

void writeStrokeDump(const std::string& dir, int frameIndex, const std::vector<Stroke>& strokes) {
    writeRows(dir, frameIndex, strokes, [](const Stroke& s, uint32_t& id, int& layer, glm::vec2& p) {
        if (s.controlPoints.empty()) return false;
        id = s.id, layer = s.layer, p = s.controlPoints[0];
        return true;
    });
    std::string text = "id,layer,change,opacity,width,r,g,b,points\n";
    char field[96];
    for (const Stroke& s : strokes) {
        if (s.controlPoints.empty()) continue;
        std::snprintf(field, sizeof field, "%u,%d,%s,%.3f,%.2f,%.4f,%.4f,%.4f,", s.id, s.layer, toString(s.change),
                      double(s.opacity), double(s.widthPx), double(s.colour.r), double(s.colour.g),
                      double(s.colour.b));
        text += field;
        for (size_t i = 0; i < s.controlPoints.size(); ++i) {
            std::snprintf(field, sizeof field, "%s%.2f %.2f", i ? ";" : "", double(s.controlPoints[i].x),
                          double(s.controlPoints[i].y));
            text += field;
        }
        text += '\n';
    }
    writeTextAtomic(strokeShapesPath(dir, frameIndex), text);
}

void writeStrokeDump(const std::string& dir, int frameIndex, const std::vector<ImpressionistStroke>& strokes) {
    writeRows(dir, frameIndex, strokes, [](const ImpressionistStroke& s, uint32_t& id, int& layer, glm::vec2& p) {
        id = s.id, layer = 0, p = s.centre;
        return true;
    });
}

}  // namespace impasto
