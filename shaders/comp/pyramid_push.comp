#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1, the lookup: a region still without a tensor takes the value of the level above
// (bilinear between parents), which push has already made dense. Run from the top down, this
// leaves every level dense, the finest included: no holes, whatever the image.
#include "common.glsl"

layout(std430, binding = 0) buffer Filled { vec4 filled[]; };
layout(push_constant) uniform Push {
    uint childOffset; uint childW; uint childH;
    uint parentOffset; uint parentW; uint parentH;
} pc;

vec4 parent(int x, int y) {
    x = clamp(x, 0, int(pc.parentW) - 1);
    y = clamp(y, 0, int(pc.parentH) - 1);
    return filled[pc.parentOffset + uint(y) * pc.parentW + uint(x)];
}

void main() {
    ivec2 r = ivec2(gl_GlobalInvocationID.xy);
    if (r.x >= int(pc.childW) || r.y >= int(pc.childH)) return;
    uint i = pc.childOffset + uint(r.y) * pc.childW + uint(r.x);
    if (filled[i].z > 0.0) return;
    // Child centre in parent coordinates: parents sit at 2p + 0.5 in child units.
    vec2 f = (vec2(r) + 0.5) * 0.5 - 0.5;
    ivec2 p0 = ivec2(floor(f));
    vec2 t = f - vec2(p0);
    vec2 a = mix(parent(p0.x, p0.y).xy, parent(p0.x + 1, p0.y).xy, t.x);
    vec2 b = mix(parent(p0.x, p0.y + 1).xy, parent(p0.x + 1, p0.y + 1).xy, t.x);
    filled[i] = vec4(mix(a, b, t.y), 1.0, kFromPush);
}
