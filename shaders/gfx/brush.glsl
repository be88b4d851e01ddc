// Brush textures and bump mapping (Chen 2011 §3.3). The atlas holds per brush an alpha mask (R) and
// a height map (G). Its u axis has three zones: [0, 1/4] the start cap, [1/4, 3/4] the body
// stretched over the whole stroke, [3/4, 1] the end cap.
#ifndef IMPASTO_BRUSH_GLSL
#define IMPASTO_BRUSH_GLSL

layout(binding = 1) uniform sampler2DArray brushes;

float brushU(float s, float strokeLength, float cap) {
    if (s < 0.0) return 0.25 * (1.0 + s / cap);
    if (s > strokeLength) return 0.75 + 0.25 * (s - strokeLength) / cap;
    return 0.25 + 0.5 * s / max(strokeLength, 1e-3);
}

// The paper's bump normal from the height differences of the neighbouring texels, in brush space
// (x along the stroke, y across it, z out of the canvas). The neighbours are taken one texel apart
// at the mip level the hardware samples, so minified strokes see smoothed relief, not aliasing.
vec3 bumpNormal(vec3 uvw, float strength) {
    float lod = max(textureQueryLod(brushes, uvw.xy).y, 0.0);
    vec2 texel = exp2(lod) / vec2(textureSize(brushes, 0).xy);
    float left = texture(brushes, uvw - vec3(texel.x, 0.0, 0.0)).g;
    float right = texture(brushes, uvw + vec3(texel.x, 0.0, 0.0)).g;
    float bottom = texture(brushes, uvw - vec3(0.0, texel.y, 0.0)).g;
    float top = texture(brushes, uvw + vec3(0.0, texel.y, 0.0)).g;
    return normalize(vec3((left - right) * strength, (bottom - top) * strength, 1.0));
}

#endif
