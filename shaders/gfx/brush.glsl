// Brush textures and bump mapping (Chen 2011 §3.3). The atlas holds per brush and relief level a layer
// (src/paint/brush_layers.hpp): the brush's alpha mask (R) and height map (G), and the height map's
// differences at that level (B, A), all at full resolution. Its u axis has three zones: [0, 1/4] the
// start cap, [1/4, 3/4] the body stretched over the whole stroke, [3/4, 1] the end cap.
#ifndef IMPASTO_BRUSH_GLSL
#define IMPASTO_BRUSH_GLSL

layout(binding = 1) uniform sampler2DArray brushes;
#include "gpu/shader_constants.h"
const ivec2 kBrushAtlasSize = ivec2(kBrushAtlasWidth, kBrushAtlasHeight);  // texels of one brush, u x v

// The layer of a brush's relief at a mip level of its height map, in [0, kReliefLevels).
uint atlasLayer(uint brush, uint reliefLevel) { return brush * uint(kReliefLevels) + reliefLevel; }

float brushU(float s, float strokeLength, float cap) {
    if (s < 0.0) return 0.25 * (1.0 + s / cap);
    if (s > strokeLength) return 0.75 + 0.25 * (s - strokeLength) / cap;
    return 0.25 + 0.5 * s / max(strokeLength, 1e-3);
}

// The paper's bump normal from the height differences of the neighbouring texels, in brush space
// (x along the stroke, y across it, z out of the canvas), from a texel's B and A: the normal is
// normalize(vec3(bumpSlope, 1)), left to the caller, which can fold the normalization into its dot
// products. The differences are baked per level of the height map (B = left - right, A = bottom - top,
// one texel apart at that level), so minified strokes see smoothed relief, not aliasing, and the mask
// and the relief cost one fetch (on lavapipe each fetch costs about what a raw draw's whole fragment
// does).
vec2 bumpSlope(vec2 slopeTexel, float strength) {
    vec2 slope = (slopeTexel - 127.5 / 255.0) * (255.0 / kReliefSlopeScale);  // in 0..255 height units
    return slope * (strength / 255.0);
}

#endif
