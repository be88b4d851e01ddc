#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1: the gradient operator (eq. 1-2), magnitude and angle (eq. 3-4), the tensor
// (eq. 5) and the magnitude threshold. Borders clamp to the nearest pixel.
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Luma { float luma[]; };
layout(std430, binding = 1) writeonly buffer PixelTensor { vec4 pixelTensor[]; };  // a, b, P, assigned
layout(push_constant) uniform Push { uint width; uint height; float threshold; } pc;

float I(int x, int y) {
    x = clamp(x, 0, int(pc.width) - 1);
    y = clamp(y, 0, int(pc.height) - 1);
    return luma[uint(y) * pc.width + uint(x)];
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= int(pc.width) || p.y >= int(pc.height)) return;
    int x = p.x, y = p.y;
    float gx = 2.0 * I(x + 1, y) - 2.0 * I(x - 1, y) + I(x + 1, y + 1) - I(x - 1, y + 1) + I(x + 1, y - 1) -
               I(x - 1, y - 1);
    float gy = I(x - 1, y + 1) + 2.0 * I(x, y + 1) + I(x + 1, y + 1) - I(x - 1, y - 1) - 2.0 * I(x, y - 1) -
               I(x + 1, y - 1);
    float P = sqrt(gx * gx + gy * gy);
    float theta = atan(gy, gx);
    bool strong = P > pc.threshold;
    vec2 t = strong ? P * vec2(cos(2.0 * theta), sin(2.0 * theta)) : vec2(0.0);
    pixelTensor[uint(y) * pc.width + uint(x)] = vec4(t, P, strong ? 1.0 : 0.0);
}
