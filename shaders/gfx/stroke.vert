#version 450
#extension GL_GOOGLE_include_directive : require
// Builds each subcurve quad from its two samples, their normals and the stroke width. Quads of one
// stroke share the edge at each sample, so a curved stroke has no cracks; the first and last quads
// reach on into the end caps. The relief's mip level is the same over a quad and is chosen here once
// rather than per fragment (on a CPU driver the fragments are the cost).
#include "stroke_interface.glsl"
#include "quad_corner.glsl"
#include "live_colour.glsl"
#include "wide_colour.glsl"
#include "brush.glsl"

layout(std430, binding = 0) readonly buffer Quads { Quad quads[]; };

layout(location = 0) out vec2 outSV;          // arc length, across (0..1)
layout(location = 1) flat out vec4 outColour;
layout(location = 2) flat out vec4 outFrame;  // tangent.xy, stroke length, cap
layout(location = 3) flat out uint outLayer;  // of the brush atlas: the brush at the quad's relief level
layout(location = 4) flat out vec4 outLight;  // the light's and the halfway vector's x, y in the stroke's frame

void main() {
    const int quad = quadIndex();
    const uint corner = quadCorner();
    Quad q = quads[quad];
    uint end = corner >> 1;
    float side = (corner & 1) == 0 ? -1.0 : 1.0;
    vec2 p = end == 0u ? q.ends.xy : q.ends.zw;
    vec2 n = end == 0u ? q.normals.xy : q.normals.zw;
    vec2 pos = p + n * side * q.arc.w;
    gl_Position = vec4(pos / pc.viewport * 2.0 - 1.0, drawOrderDepth(quad), 1.0);

    outSV = vec2(end == 0u ? q.arc.x : q.arc.y, side * 0.5 + 0.5);
    outColour = unpackUnorm4x8(q.colour);
    if (kWide) outColour.rgb = wideColours[quad].rgb;
    if (kLiveColour) outColour.rgb = liveColour(colourPoint(q.colourAt), q.arc.w);
    vec2 chord = q.ends.zw - q.ends.xy;
    vec2 tangent = dot(chord, chord) > 1e-12 ? normalize(chord) : vec2(-n.y, n.x);
    outFrame = vec4(tangent, q.arc.z, q.cap);
    // The light and halfway vectors turned into the stroke's frame (the same over the quad) rather than
    // each fragment's normal into image space, here once per vertex instead of per fragment.
    vec2 across = vec2(-tangent.y, tangent.x);  // the direction of increasing v
    outLight = vec4(dot(pc.light.xy, tangent), dot(pc.light.xy, across), dot(pc.halfway.xy, tangent),
                    dot(pc.halfway.xy, across));

    // The relief's level: the atlas texels per pixel along the body and across the stroke, rounded to
    // a whole level, whose layer the fetch reads (the caps squeeze u twice as much as the body and are
    // read a level sharper than a fetch of their own would be).
    float along = 0.5 * float(kBrushAtlasSize.x) / max(q.arc.z, 1e-3);
    float acrossTexels = float(kBrushAtlasSize.y) / max(2.0 * q.arc.w, 1e-3);
    uint level = uint(clamp(floor(log2(max(along, acrossTexels)) + 0.5), 0.0, float(kReliefLevels - 1)));
    outLayer = atlasLayer(q.brush, level);
}
