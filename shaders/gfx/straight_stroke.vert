#version 450
#extension GL_GOOGLE_include_directive : require
// Litwinowicz 1997 §3.A rendering: one quad per stroke around its clipped line, reaching the radius
// beyond both (slightly extended) end points, plus half a pixel for the antialiased edge.
#include "stroke_interface.glsl"
#include "quad_corner.glsl"
#include "live_colour.glsl"
#include "wide_colour.glsl"
#include "brush.glsl"

layout(std430, binding = 0) readonly buffer Quads { Quad quads[]; };

// What the fragment shader needs, in as few inputs as it can be (a CPU driver sets up each input of
// each triangle): antialiased, the position along the line from its middle and across it, the half
// length of the extended line and radius + 1/2; textured, the brush texture's u, v and layer.
layout(location = 0) out vec4 outLocal;
layout(location = 1) flat out vec4 outColour;

// Two signed 16-bit values in 1/64 px, the low half first, in a float's bits (impasto::setTrim).
vec2 unpackTrim(float packed) {
    int bits = floatBitsToInt(packed);
    return vec2(bitfieldExtract(bits, 0, 16), bitfieldExtract(bits, 16, 16)) / 64.0;
}

void main() {
    const int quad = quadIndex();
    const uint corner = quadCorner();
    Quad q = quads[quad];
    vec2 a = q.ends.xy, b = q.ends.zw;
    float radius = q.arc.w, extend = q.arc.x;
    float len = length(b - a);
    vec2 t = len > 1e-6 ? (b - a) / len : vec2(1.0, 0.0);
    vec2 n = vec2(-t.y, t.x);
    // Just the pixels the fragment shader can keep: the antialiased line's alpha is 0 from radius + 0.5
    // off the extended line on, and a brush texture spans radius + extend along and radius across
    // (straight_stroke.frag). On a CPU driver every fragment is paid for, kept or discarded.
    float margin = q.brush == kAntialiased ? 0.5 : 0.0;
    float reach = radius + extend + margin, side = radius + margin;
    // Corners (quad_corner.glsl): 0 = (end 1, left), 1 = (end 1, right), 2 = (end 2, left), 3 = (end 2, right).
    float alongLo = -reach, alongHi = len + reach, acrossLo = -side, acrossHi = side;
    if (floatBitsToUint(q.arc.y) != 0u || floatBitsToUint(q.arc.z) != 0u) {
        // Trimmed to the part later opaque paint leaves visible (impasto::QuadTrim): the varyings below
        // are the same functions of the position, so each pixel left in the quad gets what it would.
        vec4 trim = vec4(unpackTrim(q.arc.y), unpackTrim(q.arc.z));
        alongLo = max(alongLo, trim.x);
        alongHi = min(alongHi, trim.y);
        acrossLo = max(acrossLo, trim.z);
        acrossHi = min(acrossHi, trim.w);
    }
    float s = (corner >> 1) == 0 ? alongLo : alongHi;
    float o = (corner & 1) == 0 ? acrossLo : acrossHi;
    vec2 pos = a + t * s + n * o;
    gl_Position = vec4(pos / pc.viewport * 2.0 - 1.0, 0.0, 1.0);
    if (q.brush == kAntialiased) {
        outLocal = vec4(s - 0.5 * len, o, 0.5 * len + extend, radius + 0.5);
    } else {
        float full = len + 2.0 * (radius + extend);
        // w: a colour brush's RGBA layer + 1, which the unused cap carries (0: a grey brush).
        outLocal = vec4((s + radius + extend) / full, o / (2.0 * radius) + 0.5, float(atlasLayer(q.brush, 0u)), q.cap);
    }
    outColour = unpackUnorm4x8(q.colour);
    if (kWide) outColour.rgb = wideColours[quad].rgb;
    // Straight strokes carry their stored perturbation (Litwinowicz 1997 §3.A) in the unused normals:
    // dr, dg, db on the 0..255 scale and the intensity factor.
    if (kLiveColour)
        outColour.rgb = clamp((textureLod(frameColour, colourPoint(q.colourAt) / pc.viewport, 0.0).rgb * 255.0 + q.normals.xyz) *
                                  q.normals.w, 0.0, 255.0) / 255.0;
}
