#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1: the gradient operator (eq. 1-2), magnitude (eq. 3), the tensor (eq. 4-5) and the
// magnitude threshold. Borders clamp to the nearest pixel.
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
    bool strong = P > pc.threshold;
    // Eq. 5, P (cos 2θ, sin 2θ) with θ = atan(gy, gx) (eq. 4), without the angle: cos θ = gx / P and
    // sin θ = gy / P turn the double-angle formulas into (gx² - gy², 2 gx gy) / P. The same tensor, and
    // atan, cos and sin were most of what this pass cost a CPU driver per pixel.
    vec2 t = strong ? vec2(gx * gx - gy * gy, 2.0 * gx * gy) / P : vec2(0.0);
    pixelTensor[uint(y) * pc.width + uint(x)] = vec4(t, P, strong ? 1.0 : 0.0);
}
