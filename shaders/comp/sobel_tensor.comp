#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1: the gradient operator (eq. 1-2), magnitude (eq. 3), the tensor (eq. 4-5) and the
// magnitude threshold. Borders clamp to the nearest pixel.
//
// Each invocation makes two columns of kRun pixels from a sliding 4 x 3 window: two loads a pixel
// instead of eight, for a CPU driver pays a gather per load and lane. It writes the pixel tensors, or
// their sums over 2 x 2 blocks, or both: when every region side is even, region_sum reads the block
// sums, a quarter of the data.
//
// Without a blur before the gradient it takes the luminance straight from the frame: a separate
// luminance pass would cost a CPU driver a gather and a scatter per pixel, where here the load is one
// the window makes anyway.
#include "common.glsl"

layout(constant_id = 0) const bool kFromFrame = false;  // read I from Frame, else from Luma

layout(std430, binding = 0) readonly buffer Luma { float luma[]; };
layout(std430, binding = 1) writeonly buffer PixelTensor { vec4 pixelTensor[]; };  // a, b, P, assigned
layout(std430, binding = 2) writeonly buffer BlockTensor { vec4 blockTensor[]; };  // the same summed over 2 x 2
layout(std430, binding = 3) readonly buffer Frame { uint rgba[]; };
layout(push_constant) uniform Push {
    uint width; uint height; float threshold; uint writePixels; uint writeBlocks;
} pc;

const int kRun = 8;  // rows per invocation, even: must match kSobelRun in gpu_tensor_field.cpp

float intensity(uint i) { return kFromFrame ? luminanceOf(rgba[i]) : luma[i]; }

// The row y of the window around columns x0 and x0 + 1: I(x0 - 1), I(x0), I(x0 + 1), I(x0 + 2).
vec4 row(int x0, int y) {
    int w = int(pc.width) - 1;
    uint base = uint(clamp(y, 0, int(pc.height) - 1)) * pc.width;
    return vec4(intensity(base + uint(max(x0 - 1, 0))), intensity(base + uint(x0)),
                intensity(base + uint(min(x0 + 1, w))), intensity(base + uint(min(x0 + 2, w))));
}

// (a, b, P, assigned) of the pixel whose 3 x 3 neighbourhood is the rows above, here and below.
vec4 tensor(vec3 above, vec3 here, vec3 below) {
    float gx = 2.0 * (here.z - here.x) + (below.z - below.x) + (above.z - above.x);
    float gy = (below.x + 2.0 * below.y + below.z) - (above.x + 2.0 * above.y + above.z);
    float P = sqrt(gx * gx + gy * gy);
    bool strong = P > pc.threshold;
    // Eq. 5, P (cos 2θ, sin 2θ) with θ = atan(gy, gx) (eq. 4), without the angle: cos θ = gx / P and
    // sin θ = gy / P turn the double-angle formulas into (gx² - gy², 2 gx gy) / P. The same tensor, and
    // atan, cos and sin were most of what this pass cost a CPU driver per pixel.
    vec2 t = strong ? vec2(gx * gx - gy * gy, 2.0 * gx * gy) / P : vec2(0.0);
    return vec4(t, P, strong ? 1.0 : 0.0);
}

void main() {
    int x0 = 2 * int(gl_GlobalInvocationID.x), y0 = int(gl_GlobalInvocationID.y) * kRun;
    if (x0 >= int(pc.width) || y0 >= int(pc.height)) return;
    bool second = x0 + 1 < int(pc.width);
    uint blocksPerRow = (pc.width + 1u) / 2u;
    vec4 above = row(x0, y0 - 1), here = row(x0, y0), block = vec4(0.0);
    for (int j = 0; j < kRun; ++j) {
        int y = y0 + j;
        if (y >= int(pc.height)) break;
        vec4 below = row(x0, y + 1);
        vec4 t0 = tensor(above.xyz, here.xyz, below.xyz);
        vec4 t1 = second ? tensor(above.yzw, here.yzw, below.yzw) : vec4(0.0);
        if (pc.writePixels != 0u) {
            uint i = uint(y) * pc.width + uint(x0);
            pixelTensor[i] = t0;
            if (second) pixelTensor[i + 1u] = t1;
        }
        block += t0 + t1;
        if ((j & 1) == 1 || y + 1 == int(pc.height)) {
            if (pc.writeBlocks != 0u) blockTensor[uint(y / 2) * blocksPerRow + gl_GlobalInvocationID.x] = block;
            block = vec4(0.0);
        }
        above = here;
        here = below;
    }
}
