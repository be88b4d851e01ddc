// Chen 2011 §3.2.1: the anchors of a layer at the centres of its grid cells, jittered by the seed,
// in a seeded random painting order. The same cell always gets the same anchor for a seed, so a
// frame that needs a new stroke in a cell puts it where a fresh painting would.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include "base/params.hpp"
#include "field/tensor_pyramid.hpp"

namespace impasto {

struct GridAnchor {
    glm::vec2 position;
    int cellX, cellY;
};

// Cells whose detail class is below layer.minDetail get no anchor (detail may be null).
std::vector<GridAnchor> gridAnchors(int width, int height, const LayerParams& layer, const DetailMap* detail,
                                    float jitter, uint64_t seed, int layerIndex);

}  // namespace impasto
