// Stroke lifetimes from a --dump-strokes folder (DIR/strokes_00000.csv ..., header `id,layer,x,y`): how many
// strokes each frame has, how many are born and die, and the survival of DESIGN.md (the share of frame t-1's
// strokes that live on in frame t). A coherent painting keeps survival near 1.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "strokes/stroke.hpp"

namespace impasto {

struct StrokeAnchor {
    uint32_t id = 0;
    int layer = 0;
    double x = 0, y = 0;
};

// One CSV of a dump. Error "cannot read 'DIR/strokes_00003.csv': line 7: <problem>" for a missing or
// wrong header, a line without four fields, a field that is not a number, or a (layer, id) given twice.
std::vector<StrokeAnchor> readStrokeDump(const std::string& csvPath);

// One row of a curly dump's DIR/shapes_00000.csv (io/stroke_dump.hpp), in draw order.
struct StrokeShape {
    uint32_t id = 0;
    int layer = 0;
    StrokeChange change = StrokeChange::Born;
    float opacity = 1.f, widthPx = 1.f;
    glm::vec3 colour{0.f};
    std::vector<glm::vec2> points;  // the control points C0 .. Cn
};

// Error "cannot read 'PATH': line N: <problem>" as readStrokeDump.
std::vector<StrokeShape> readStrokeShapes(const std::string& csvPath);

struct StrokeFrameStats {
    int strokes = 0;
    int births = 0;         // (layer, id) not in the previous frame; frame 0: all of them
    int deaths = 0;         // of the previous frame, gone now
    double survival = 1.0;  // (previous - deaths) / previous; 1 for frame 0 and after an empty frame
};

struct StrokeStats {
    std::vector<StrokeFrameStats> frames;
    // Over frames 1 .. n-1 (frame 0 has no predecessor); all 1 / 0 when there is only one frame.
    double meanSurvival = 1, minSurvival = 1;
    double meanBirths = 0, meanDeaths = 0;
    double meanStrokes = 0;  // over all frames
};

// Each frame's anchors, keyed by (layer, id).
StrokeStats strokeStats(const std::vector<std::vector<StrokeAnchor>>& frames);

// Reads DIR/strokes_%05d.csv from 0 (or 1) up to the first missing number, at most maxFrames (0 = all).
// Error when the folder is missing or holds no dump.
StrokeStats readStrokeStats(const std::string& dir, int maxFrames = 0);

}  // namespace impasto
