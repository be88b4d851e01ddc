#version 450
#extension GL_GOOGLE_include_directive : require
// Grey-scale intensity I(x, y) of the frame (Rec. 601 weights), the input of the gradient operator.
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Frame { uint rgba[]; };
layout(std430, binding = 1) writeonly buffer Luma { float luma[]; };
layout(push_constant) uniform Push { uint width; uint height; } pc;

void main() {
    uvec2 p = gl_GlobalInvocationID.xy;
    if (p.x >= pc.width || p.y >= pc.height) return;
    uint i = p.y * pc.width + p.x;
    vec4 c = unpackUnorm4x8(rgba[i]);
    luma[i] = dot(c.rgb, vec3(0.299, 0.587, 0.114));
}
