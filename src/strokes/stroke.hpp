// A brush stroke as the CPU plans it and the painter draws it.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace impasto {

struct Stroke {
    uint32_t id = 0;                       // stable across frames
    int layer = 0;                         // index into CurlyParams::layers, coarse = 0
    std::vector<glm::vec2> controlPoints;  // C0 (the anchor) .. Cn, in pixels of the frame
    glm::vec3 colour{0.f};                 // linear-ish RGB in [0,1] (the image's own encoding)
    float widthPx = 1.f;
    uint32_t brush = 0;                    // procedural brush style index
    float opacity = 1.f;
};

}  // namespace impasto
