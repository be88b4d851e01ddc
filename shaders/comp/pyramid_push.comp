#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1, the lookup for one level: its entries still without a tensor take the value of the
// level above (pyramid.glsl). Run from the top down, this leaves every level dense, the finest
// included: no holes, whatever the image.
#include "common.glsl"

layout(std430, binding = 0) buffer Filled { vec4 filled[]; };
#define PYRAMID_PUSH
#include "pyramid.glsl"
layout(push_constant) uniform Push {
    uint childOffset; uint childW; uint childH;
    uint parentOffset; uint parentW; uint parentH;
} pc;

void main() {
    ivec2 r = ivec2(gl_GlobalInvocationID.xy);
    if (r.x >= int(pc.childW) || r.y >= int(pc.childH)) return;
    pushInto(pc.childOffset, ivec2(pc.childW, pc.childH), pc.parentOffset, ivec2(pc.parentW, pc.parentH), r);
}
