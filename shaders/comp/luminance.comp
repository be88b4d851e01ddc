#version 450
#extension GL_GOOGLE_include_directive : require
// Grey-scale intensity I(x, y) of the frame, the input of the gradient operator, where a blur comes
// before the gradient; without one, sobel_tensor.comp reads the frame itself.
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Frame { uint rgba[]; };
layout(std430, binding = 1) writeonly buffer Luma { float luma[]; };
layout(push_constant) uniform Push { uint width; uint height; } pc;

void main() {
    uvec2 p = gl_GlobalInvocationID.xy;
    if (p.x >= pc.width || p.y >= pc.height) return;
    uint i = p.y * pc.width + p.x;
    luma[i] = luminanceOf(rgba[i]);
}
