// What the stroke vertex and fragment shaders share: the subcurve quad instance and the push constants.
#ifndef IMPASTO_STROKE_INTERFACE_GLSL
#define IMPASTO_STROKE_INTERFACE_GLSL

// One subcurve quad (Chen 2011 §3.3): a piece of a stroke between two curve samples. Matches
// impasto::QuadInstance in src/paint/stroke_quads.hpp (std430, 64 bytes).
struct Quad {
    vec4 ends;     // p0.xy, p1.xy in pixels
    vec4 normals;  // unit normals across the stroke at p0 and p1 (shared with the neighbouring quads)
    vec4 arc;      // s0, s1: arc length from C0 in pixels (negative in the start cap); stroke length; half width
    uint colour;   // packed RGBA8, alpha = opacity
    uint brush;    // layer of the brush atlas
    float cap;     // length of each end cap in pixels
    uint colourAt; // where a live colour is sampled: x | y << 16, in quarter pixels
};

// Quad::brush of a straight stroke drawn as an antialiased line rather than with a brush texture
// (kAntialiasedBrush in src/paint/stroke_quads.hpp).
const uint kAntialiased = 0xFFFFFFFFu;

// The depth of a quad: its place in the draw order, later nearer (1 - (i + 1) / 2^24, exact in a
// float and in a 32-bit float depth buffer for the first 2^24 - 1 quads). The opaque-core pass writes
// it and the painting tests against it, so a fragment some later opaque paint covers is never shaded.
float drawOrderDepth(int instance) { return 1.0 - float(min(instance + 1, 1 << 24)) * exp2(-24.0); }

// A canvas of more than 8 bits (set at pipeline creation): the quads' colours come at full depth from
// the wide colour buffer (wide_colour.glsl) and are not clamped to white, so a frame's highlights above
// it stay in the painting.
layout(constant_id = 4) const bool kWide = false;

layout(push_constant) uniform Push {
    vec4 light;     // xyz: unit vector towards the light (x right, y down, z out of the canvas); w: bump strength
    vec4 shading;   // diffuse, specular, shininess, unused
    vec4 halfway;   // xyz: unit halfway vector between the light and the viewer (+z); w: its flat-canvas
                    // specular term, pow(halfway.z, shininess)
    vec2 viewport;  // target size in pixels
} pc;

#endif
