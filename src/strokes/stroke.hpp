// A brush stroke as the CPU plans it and the painter draws it.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace impasto {

// What the last frame did to a stroke (Chen 2011 §3.2-3.4), for the stroke dumps and `impasto eval --explain`.
enum class StrokeChange : uint8_t {
    Born,      // new where its layer had become sparse (every stroke of a first frame or a cut)
    GapFill,   // new, to close a hole in the coarse layer's coverage
    Kept,      // carried: the warp moved it, its shape still fits
    Extended,  // carried and still fitting, grown where the fresh trace reached further
    Shortened, // carried, its end no longer fitting: cut back to the part that still does
    Reshaped,  // carried, no longer fitting: re-traced and blended with its warped shape (§3.4)
    Retiring   // fading out: left the frame, crowds an older stroke, or its detail is gone
};
const char* toString(StrokeChange c);

struct Stroke {
    uint32_t id = 0;                       // stable across frames
    int layer = 0;                         // index into CurlyParams::layers, coarse = 0
    std::vector<glm::vec2> controlPoints;  // C0 (the anchor) .. Cn, in pixels of the frame
    glm::vec3 colour{0.f};                 // linear-ish RGB in [0,1] (the image's own encoding)
    float widthPx = 1.f;
    uint32_t brush = 0;                    // procedural brush style index
    float opacity = 1.f;
    StrokeChange change = StrokeChange::Born;
};

}  // namespace impasto
