#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1 step 1: the pyramid's base level is the normalised tensor sum of each region, so
// that regions dense with edge pixels do not outweigh sparse ones. Regions without edges stay empty.
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Sums { vec4 sums[]; };
layout(std430, binding = 1) writeonly buffer Pyramid { vec4 pyramid[]; };
layout(push_constant) uniform Push { uint regionsX; uint regionsY; } pc;

void main() {
    uvec2 r = gl_GlobalInvocationID.xy;
    if (r.x >= pc.regionsX || r.y >= pc.regionsY) return;
    uint i = r.y * pc.regionsX + r.x;
    vec4 s = sums[i];
    vec2 t = normalizedTensor(s.xy);
    bool assigned = s.w > 0.0 && dot(t, t) > 0.0;
    pyramid[i] = assigned ? vec4(t, 1.0, kFromEdges) : vec4(0.0);
}
