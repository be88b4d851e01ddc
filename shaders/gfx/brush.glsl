// Brush textures and bump mapping (Chen 2011 §3.3). The atlas holds per brush an alpha mask (R), a
// height map (G) and the height map's baked differences (B, A). Its u axis has three zones: [0, 1/4] the start cap, [1/4, 3/4] the body
// stretched over the whole stroke, [3/4, 1] the end cap.
#ifndef IMPASTO_BRUSH_GLSL
#define IMPASTO_BRUSH_GLSL

layout(binding = 1) uniform sampler2DArray brushes;
const ivec2 kBrushAtlasSize = ivec2(256, 64);  // texels of one brush, u x v: must match brushes.hpp

float brushU(float s, float strokeLength, float cap) {
    if (s < 0.0) return 0.25 * (1.0 + s / cap);
    if (s > strokeLength) return 0.75 + 0.25 * (s - strokeLength) / cap;
    return 0.25 + 0.5 * s / max(strokeLength, 1e-3);
}

// The paper's bump normal from the height differences of the neighbouring texels, in brush space
// (x along the stroke, y across it, z out of the canvas). The differences are baked per mip level
// (B = left - right, A = bottom - top, one texel apart at that level; stroke_renderer.cpp), so minified
// strokes see smoothed relief, not aliasing, and the relief costs one fetch of one level.
const float kSlopeScale = 2.0;  // must match stroke_renderer.cpp
vec3 bumpNormal(vec3 uvw, float level, float strength) {
    vec2 slope = (textureLod(brushes, uvw, level).ba - 127.5 / 255.0) * (255.0 / kSlopeScale);  // in 0..255 height units
    return normalize(vec3(slope * (strength / 255.0), 1.0));
}

#endif
