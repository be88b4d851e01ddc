// Procedural brush textures (Chen 2011 §3.3, Fig. 8): every brush style has an alpha mask that gives the
// stroke its outline and a grey height map whose bump-mapped lighting makes it look like paint.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "gpu/shader_constants.h"

namespace impasto {

// kBrushAtlasWidth (u, along the stroke) x kBrushAtlasHeight (v, across it): gpu/shader_constants.h.

// How the renderer maps the texture onto a stroke of width w through C0..Cn:
//   u in [0, 0.25]    start cap, drawn over the w/2 before C0
//   u in [0.25, 0.75] body, stretched over the whole curve from C0 to Cn
//   u in [0.75, 1]    end cap, the w/2 beyond Cn
//   v in [0, 1]       across the width
// Alpha is exactly 255 wherever |v - 0.5| < 0.35 on the body and near the cap joins (u = 0.25, 0.75),
// including the texels a bilinear fetch there would blend, so stroke coverage can be reasoned about; it
// falls smoothly to 0 at the sides and at u = 0 and u = 1.
struct BrushAtlas {
    int width = 0, height = 0, count = 0;
    // count layers of height rows of width texels, 2 bytes each: R = alpha, G = height.
    // Texel (layer, x, y) starts at byte ((layer * height + y) * width + x) * 2.
    std::vector<uint8_t> texels;

    uint8_t alphaAt(int layer, int x, int y) const { return texels[offset(layer, x, y)]; }
    uint8_t heightAt(int layer, int x, int y) const { return texels[offset(layer, x, y) + 1]; }
    size_t offset(int layer, int x, int y) const { return ((size_t(layer) * height + y) * width + x) * 2; }
};

// The styles cycle in this order; brush i has style i % 4 and its own random details.
enum class BrushStyle { FlatBristle, RoundSoft, DryStreaky, PaletteKnife };
BrushStyle brushStyleOf(int brushIndex);
const char* brushStyleName(BrushStyle style);

// count >= 1 brushes of kBrushAtlasWidth x kBrushAtlasHeight. The same seed gives the same bytes on every
// run (own PRNG, no std distributions).
BrushAtlas makeBrushAtlas(int count, uint64_t seed = 7);

// For looking at the brushes: one row per brush, its alpha mask on the left and its height map on the
// right (CV_8UC1, for a tool to write).
cv::Mat brushAtlasSheet(const BrushAtlas& atlas);

}  // namespace impasto
