#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1 steps 2-3 for one level: the next level up from this filled one (pyramid.glsl).
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Filled { vec4 filled[]; };
layout(std430, binding = 1) buffer Raw { vec4 raw[]; };
#define PYRAMID_PULL
#include "pyramid.glsl"
layout(push_constant) uniform Push {
    uint childOffset; uint childW; uint childH;
    uint parentOffset; uint parentW; uint parentH;
} pc;

void main() {
    ivec2 r = ivec2(gl_GlobalInvocationID.xy);
    if (r.x >= int(pc.parentW) || r.y >= int(pc.parentH)) return;
    raw[pc.parentOffset + uint(r.y) * pc.parentW + uint(r.x)] =
        pulledAt(pc.childOffset, ivec2(pc.childW, pc.childH), r);
}
