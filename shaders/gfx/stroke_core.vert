#version 450
#extension GL_GOOGLE_include_directive : require
// The opaque core of each subcurve quad, for the depth-only pass before the painting: the part of the
// quad that stroke.frag is sure to paint with alpha exactly 1, at the quad's draw-order depth. The
// painting then shades no fragment that a later core hides: such a fragment's colour would be
// replaced whole by the opaque one drawn over it, so the picture is the same to the bit. The hidden
// fragments are still rasterized and depth-tested, but not shaded: on lavapipe that is 10-25% of the
// painting at 1024x768, the core pass's own cost taken off.
//
// Where alpha is 1: the stroke at full opacity, on the brush's body (arc length 0 .. stroke length,
// u in [1/4, 3/4]) and within |v - 1/2| < 0.35 across it (brushes.hpp guarantees that, bilinear
// neighbours included). The core keeps to |v - 1/2| < 0.3: the painting interpolates v over the
// quad's two triangles, which on a quad whose sides are not parallel strays a little from the
// straight-line parameter this shader places the core's corners with. And it stops half a pixel
// short of the quad's ends: a pixel centre on the edge a quad shares with the one before may be
// painted by that earlier quad alone, and a core reaching onto it would hide it.
#include "stroke_interface.glsl"
#include "quad_corner.glsl"

layout(std430, binding = 0) readonly buffer Quads { Quad quads[]; };

const float kCoreSide = 0.6;  // of the half width

void main() {
    const int quad = quadIndex();
    const uint corner = quadCorner();
    Quad q = quads[quad];
    uint end = corner >> 1;
    float side = (corner & 1) == 0 ? -1.0 : 1.0;
    // The body's share of the quad, as parameters of its chord: 0 at s0, 1 at s1.
    float s0 = q.arc.x, s1 = q.arc.y, len = q.arc.z;
    float span = s1 - s0;
    vec2 chord = q.ends.zw - q.ends.xy;
    float chordLength = max(length(chord), 1e-3);
    float inset = 0.5 / chordLength;
    float t0 = span > 0.0 ? clamp((0.0 - s0) / span, 0.0, 1.0) + inset : 1.0;
    float t1 = span > 0.0 ? clamp((len - s0) / span, 0.0, 1.0) - inset : 0.0;
    // Only a quad close to a rectangle: where the curve turns sharply its normals part, the quad
    // folds over itself, and the painting covers less than a core between its sides would.
    vec2 along = chord / chordLength;
    bool square = chordLength > 1.0 && dot(q.normals.xy, q.normals.zw) > 0.9 &&
                  abs(dot(q.normals.xy, along)) < 0.3 && abs(dot(q.normals.zw, along)) < 0.3;
    bool opaque = (q.colour >> 24) == 255u && t1 > t0 && square;
    float t = end == 0u ? t0 : t1;
    vec2 p = mix(q.ends.xy, q.ends.zw, t);
    vec2 n = mix(q.normals.xy, q.normals.zw, t);
    vec2 pos = p + n * side * kCoreSide * q.arc.w;
    // A quad with no opaque core collapses to a point outside the view: nothing rasterized.
    gl_Position = opaque ? vec4(pos / pc.viewport * 2.0 - 1.0, drawOrderDepth(quad), 1.0)
                         : vec4(-2.0, -2.0, 0.0, 1.0);
}
