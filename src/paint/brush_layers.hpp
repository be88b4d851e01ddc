// The brush atlas as the stroke shaders read it: one full-resolution layer per brush and relief level,
// so that a fragment reads its brush's mask and relief with a single fetch (Chen 2011 §3.3).
#pragma once

#include <cstdint>
#include <vector>

#include "paint/brushes.hpp"

namespace impasto {

// kReliefLevels levels of relief per brush (gpu/shader_constants.h): the box-filtered mip levels of a
// kBrushAtlasWidth x kBrushAtlasHeight height map down to one texel across.
static_assert((kBrushAtlasHeight >> (kReliefLevels - 1)) == 1 && kBrushAtlasWidth >= kBrushAtlasHeight);

// Layer brush * kReliefLevels + level, each kBrushAtlasWidth x kBrushAtlasHeight RGBA8 texels:
//   R the brush's alpha mask and G its height map, both at full resolution in every layer;
//   B, A the bump normal's height differences (left - right, bottom - top) of the height map
//     box-filtered to `level`, one texel apart at that level, each as 0.5 + kReliefSlopeScale *
//     difference / 255 (clamped), and resampled bilinearly to full resolution: what a fetch of
//     that level would read, give or take rounding and a texel's blur.
// Then, where the atlas has colours, one layer per brush of its RGBA colour texture
// (brushColourLayer). Texel (layer, x, y) starts at byte ((layer * height + y) * width + x) * 4.
std::vector<uint8_t> bakeBrushLayers(const BrushAtlas& atlas);

}  // namespace impasto
