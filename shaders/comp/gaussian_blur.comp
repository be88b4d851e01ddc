#version 450
#extension GL_GOOGLE_include_directive : require
// One direction of a separable Gaussian blur of the luminance (Litwinowicz 1997 §3.A: edges for
// clipping are found on a blurred intensity image; §3.B: orientation comes from a wider blur).
// Borders clamp to the nearest pixel.
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Source { float source[]; };
layout(std430, binding = 1) writeonly buffer Target { float target[]; };
layout(push_constant) uniform Push { uint width; uint height; int radius; float sigma; uint vertical; } pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= int(pc.width) || p.y >= int(pc.height)) return;
    ivec2 step = pc.vertical != 0u ? ivec2(0, 1) : ivec2(1, 0);
    float sum = 0.0, weight = 0.0;
    for (int i = -pc.radius; i <= pc.radius; ++i) {
        ivec2 q = clamp(p + i * step, ivec2(0), ivec2(int(pc.width) - 1, int(pc.height) - 1));
        float k = exp(-0.5 * float(i * i) / (pc.sigma * pc.sigma));
        sum += k * source[uint(q.y) * pc.width + uint(q.x)];
        weight += k;
    }
    target[uint(p.y) * pc.width + uint(p.x)] = sum / weight;
}
