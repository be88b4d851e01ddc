// Procedural brush textures (Chen 2011 §3.3, Fig. 8): every brush style has an alpha mask that gives the
// stroke its outline and a grey height map whose bump-mapped lighting makes it look like paint.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "base/params.hpp"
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
    // Empty, or per brush its colour texture (RGBA8, width x height, same order as texels): white with
    // the brush's alpha for a brush that has none. It multiplies the stroke colour (stroke.frag,
    // straight_stroke.frag).
    std::vector<uint8_t> colours;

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

// The procedural brushes, then the artist's, each resampled to kBrushAtlasWidth x kBrushAtlasHeight
// (box filter when smaller, bilinear when larger): the alpha mask as given, the relief as given, and
// for an RGBA texture its alpha as the mask, its luminance as the relief and its colour in `colours`.
BrushAtlas makeBrushAtlas(int count, const std::vector<UserBrush>& user, uint64_t seed = 7);

// The atlas layer of brush b's colour texture when the atlas has colours (count brushes in all): after
// every brush's relief layers (brush_layers.hpp).
inline uint32_t brushColourLayer(uint32_t count, uint32_t b) { return count * uint32_t(kReliefLevels) + b; }

// For looking at the brushes: one row per brush, its alpha mask on the left and its height map on the
// right (CV_8UC1, for a tool to write).
cv::Mat brushAtlasSheet(const BrushAtlas& atlas);

}  // namespace impasto
