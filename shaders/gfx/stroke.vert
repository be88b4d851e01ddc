#version 450
#extension GL_GOOGLE_include_directive : require
// Builds each subcurve quad from its two samples, their normals and the stroke width. Quads of one
// stroke share the edge at each sample, so a curved stroke has no cracks. Everything that is the same
// over a quad is worked out here once rather than per fragment (on a CPU driver the fragments are the
// cost): the brush's u (linear within a quad, since the caps are quads of their own), the relief's mip
// level, and the light and halfway vectors turned into brush space.
#include "stroke_interface.glsl"
#include "live_colour.glsl"
#include "brush.glsl"

layout(std430, binding = 0) readonly buffer Quads { Quad quads[]; };

layout(location = 0) out vec2 outUV;          // brush atlas u (along), v (across, 0..1)
layout(location = 1) flat out vec4 outColour;
layout(location = 2) flat out vec4 outLight;  // light.xy, halfway.xy in brush space (z is the canvas's)
layout(location = 3) flat out uint outBrush;  // atlas layer | relief mip level << 16

void main() {
    Quad q = quads[gl_InstanceIndex];
    // Triangle strip: 0 = (p0, left), 1 = (p0, right), 2 = (p1, left), 3 = (p1, right).
    uint end = uint(gl_VertexIndex) >> 1;
    float side = (gl_VertexIndex & 1) == 0 ? -1.0 : 1.0;
    vec2 p = end == 0u ? q.ends.xy : q.ends.zw;
    vec2 n = end == 0u ? q.normals.xy : q.normals.zw;
    vec2 pos = p + n * side * q.arc.w;
    gl_Position = vec4(pos / pc.viewport * 2.0 - 1.0, 0.0, 1.0);

    float u0 = brushU(q.arc.x, q.arc.z, q.cap), u1 = brushU(q.arc.y, q.arc.z, q.cap);
    outUV = vec2(end == 0u ? u0 : u1, side * 0.5 + 0.5);
    outColour = unpackUnorm4x8(q.colour);
    if (pc.shading.w > 0.5) outColour.rgb = liveColour(colourPoint(q.colourAt), q.arc.w);

    vec2 chord = q.ends.zw - q.ends.xy;
    vec2 t = dot(chord, chord) > 1e-12 ? normalize(chord) : vec2(-n.y, n.x);
    vec2 b = vec2(-t.y, t.x);  // across the stroke, the direction of increasing v
    outLight = vec4(dot(pc.light.xy, t), dot(pc.light.xy, b), dot(pc.halfway.xy, t), dot(pc.halfway.xy, b));

    // The relief's level: the atlas texels per pixel along and across this quad, rounded to a whole
    // level so the fetch reads one level, not two.
    float along = abs(u1 - u0) * float(kBrushAtlasSize.x) / max(abs(q.arc.y - q.arc.x), 1e-3);
    float across = float(kBrushAtlasSize.y) / max(2.0 * q.arc.w, 1e-3);
    uint level = uint(clamp(floor(log2(max(along, across)) + 0.5), 0.0, 15.0));
    outBrush = q.brush | (level << 16);
}
