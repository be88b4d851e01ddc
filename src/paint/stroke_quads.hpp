// Strokes → subcurve quads (Chen 2011 §3.3): one instance per piece of the sampled B-spline, plus
// an end cap at each end so the brush tip lies beyond C0 and Cn and the whole curve is solid paint.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <glm/vec4.hpp>

#include "base/params.hpp"
#include "strokes/bspline.hpp"
#include "strokes/stroke.hpp"

namespace impasto {

// Matches `Quad` in shaders/gfx/stroke_interface.glsl (std430, 64 bytes).
struct QuadInstance {
    glm::vec4 ends;     // p0.xy, p1.xy
    glm::vec4 normals;  // n0.xy, n1.xy
    glm::vec4 arc;      // s0, s1, stroke length, half width
    uint32_t colour;    // RGBA8
    uint32_t brush;
    float cap;
    uint32_t colourAt;  // where a live colour is sampled (packColourPoint)
};
static_assert(sizeof(QuadInstance) == 64);

// How the renderer reads the quads: subcurve pieces of curly strokes (bump-mapped brush), or one
// quad per straight stroke around its line (the impressionist style).
enum class QuadKind { Subcurve, StraightStroke };

// brush value of a straight stroke drawn antialiased, without a texture.
constexpr uint32_t kAntialiasedBrush = 0xFFFFFFFFu;

struct QuadBatch {
    QuadKind kind = QuadKind::Subcurve;
    std::vector<QuadInstance> quads;
    std::vector<uint32_t> layerStart;  // quads of layer L are [layerStart[L], layerStart[L+1])
    std::vector<uint32_t> strokesPerLayer;
    // A painting of more than 8 bits (set by its owner, kept by the builders): per quad its colour at
    // full depth, RGB in 0..1 and above 1 where the frame holds more than white, alpha the opacity. The
    // quads' packed colour stays filled as well (the opaque-core pass reads its alpha).
    bool wide = false;
    std::vector<glm::vec4> wideColours;
};

// Samples every stroke's spline (fixed or adaptive tessellation) and emits its quads, layer by layer
// in the strokes' order. `layers` is the number of painting layers.
QuadBatch buildQuads(const std::vector<Stroke>& strokes, int layers, const CurlyParams& params);
// The same into `out`, reusing its storage (a painter refills one batch every frame). centreLines, if
// given, holds per stroke its centre line as strokeCentreLine samples it with these params (the
// stroke set keeps them from coverage marking), so that the quads need not sample it again; a null
// or empty entry is sampled here.
void buildQuads(const std::vector<Stroke>& strokes, int layers, const CurlyParams& params, QuadBatch& out,
                const std::vector<const std::vector<CurveSample>*>* centreLines = nullptr);

// A straight stroke's quad cut down to part of its rectangle (HiddenStrokes, where later opaque paint
// hides the rest): the range along its line, from its first end as straight_stroke.vert measures it,
// and across it, to the left of its direction positive. The quad carries them in arc.y (along) and
// arc.z (across), whose straight strokes have no other use, each as two signed 16-bit values in 1/64 px,
// the lower bound in the low half; both 0 (as the builders leave them) is the whole quad.
struct QuadTrim {
    float alongLo, alongHi, acrossLo, acrossHi;
};
// Sets q's trim, rounded outward to the 1/64 px; leaves q whole, and returns false, where a bound lies
// beyond the +-511 px the 16 bits hold or the range is empty.
bool setTrim(QuadInstance& q, const QuadTrim& trim);
// q's trim, or none for a whole quad.
std::optional<QuadTrim> trimOf(const QuadInstance& q);

// RGBA8 as the shaders unpack it (unpackUnorm4x8): colour in [0, 1], opacity as alpha.
uint32_t packColour(glm::vec3 colour, float opacity);
// A point in pixels as live_colour.glsl unpacks it: x | y << 16 in quarter pixels, clamped to 0..16383.75.
uint32_t packColourPoint(glm::vec2 p);

}  // namespace impasto
