#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1: the gradient operator (eq. 1-2), magnitude (eq. 3), the tensor (eq. 4-5) and the
// magnitude threshold. Borders clamp to the nearest pixel.
//
// Each invocation makes four columns of kRun pixels from a sliding 6 x 3 window: one and a half
// loads a pixel instead of eight, for a CPU driver pays a gather per load and lane. It writes what
// the passes after it and the CPU need of the pixels' tensors: the tensors themselves, their sums
// over 2 x 2 blocks (when every region side is even, region_sum reads these, a quarter of the data),
// their sums over 4 x 4 regions (the default pyramid base, which then needs no pass of its own), the
// magnitude P alone (the CPU's readback, a quarter of the tensors), or any of them.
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
layout(std430, binding = 4) writeonly buffer RegionTensor { vec4 regionTensor[]; };  // summed over 4 x 4
layout(std430, binding = 5) writeonly buffer Magnitude { float magnitude[]; };         // P alone, per pixel
// Each pixel's verdict on the frame before (0 none, 1 weak, 2 strong), when the threshold has hysteresis.
layout(std430, binding = 6) buffer Verdict { uint verdict[]; };
layout(push_constant) uniform Push {
    uint width; uint height; float threshold; uint writePixels; uint writeBlocks; uint writeRegions;
    uint writeMagnitude; float hysteresis;
} pc;

const int kRun = kSobelRun;  // rows per invocation (gpu/shader_constants.h)

float intensity(uint i) { return kFromFrame ? luminanceOf(rgba[i]) : luma[i]; }

// The row y of the window around columns x0 .. x0 + 3: I(x0 - 1) .. I(x0 + 4).
float[6] row(int x0, int y) {
    int w = int(pc.width) - 1;
    uint base = uint(clamp(y, 0, int(pc.height) - 1)) * pc.width;
    float[6] r;
    for (int i = 0; i < 6; ++i) r[i] = intensity(base + uint(clamp(x0 - 1 + i, 0, w)));
    return r;
}

// (a, b, P, assigned) of the pixel whose 3 x 3 neighbourhood is the rows above, here and below.
// With hysteresis, a pixel keeps the frame before's verdict unless P leaves the band of +-hysteresis
// around the threshold: on a noisy still, pixels whose gradient sits at the threshold would otherwise
// flip every frame, and every region filled from them would turn.
vec4 tensor(vec3 above, vec3 here, vec3 below, uint i) {
    float gx = 2.0 * (here.z - here.x) + (below.z - below.x) + (above.z - above.x);
    float gy = (below.x + 2.0 * below.y + below.z) - (above.x + 2.0 * above.y + above.z);
    float P = sqrt(gx * gx + gy * gy);
    float threshold = pc.threshold;
    if (pc.hysteresis > 0.0) {
        uint before = verdict[i];
        if (before != 0u) threshold *= before == 2u ? 1.0 - pc.hysteresis : 1.0 + pc.hysteresis;
    }
    bool strong = P > threshold;
    if (pc.hysteresis > 0.0) verdict[i] = strong ? 2u : 1u;
    // Eq. 5, P (cos 2θ, sin 2θ) with θ = atan(gy, gx) (eq. 4), without the angle: cos θ = gx / P and
    // sin θ = gy / P turn the double-angle formulas into (gx² - gy², 2 gx gy) / P. The same tensor, and
    // atan, cos and sin were most of what this pass cost a CPU driver per pixel.
    vec2 t = strong ? vec2(gx * gx - gy * gy, 2.0 * gx * gy) / P : vec2(0.0);
    return vec4(t, P, strong ? 1.0 : 0.0);
}

void main() {
    int x0 = 4 * int(gl_GlobalInvocationID.x), y0 = int(gl_GlobalInvocationID.y) * kRun;
    if (x0 >= int(pc.width) || y0 >= int(pc.height)) return;
    int columns = min(4, int(pc.width) - x0);
    uint blocksPerRow = (pc.width + 1u) / 2u, firstBlock = 2u * gl_GlobalInvocationID.x;
    uint regionsPerRow = (pc.width + 3u) / 4u;
    float above[6] = row(x0, y0 - 1), here[6] = row(x0, y0);
    vec4 block[2] = vec4[2](vec4(0.0), vec4(0.0)), region = vec4(0.0);
    for (int j = 0; j < kRun; ++j) {
        int y = y0 + j;
        if (y >= int(pc.height)) break;
        float below[6] = row(x0, y + 1);
        for (int c = 0; c < 4; ++c) {
            uint i = uint(y) * pc.width + uint(x0 + c);
            vec4 t = c < columns ? tensor(vec3(above[c], above[c + 1], above[c + 2]),
                                          vec3(here[c], here[c + 1], here[c + 2]),
                                          vec3(below[c], below[c + 1], below[c + 2]), i)
                                 : vec4(0.0);
            if (pc.writePixels != 0u && c < columns) pixelTensor[i] = t;
            if (pc.writeMagnitude != 0u && c < columns) magnitude[i] = t.z;
            block[c / 2] += t;
        }
        bool lastRow = y + 1 == int(pc.height);
        if ((j & 1) == 1 || lastRow) {
            if (pc.writeBlocks != 0u) {
                uint i = uint(y / 2) * blocksPerRow + firstBlock;
                blockTensor[i] = block[0];
                if (columns > 2) blockTensor[i + 1u] = block[1];
            }
            region += block[0] + block[1];
            block[0] = vec4(0.0);
            block[1] = vec4(0.0);
        }
        if ((j & 3) == 3 || lastRow) {
            if (pc.writeRegions != 0u) regionTensor[uint(y / 4) * regionsPerRow + gl_GlobalInvocationID.x] = region;
            region = vec4(0.0);
        }
        above = here;
        here = below;
    }
}
