#version 450
#extension GL_GOOGLE_include_directive : require
// One direction of a separable Gaussian blur of the luminance (Litwinowicz 1997 §3.A: edges for
// clipping are found on a blurred intensity image; §3.B: orientation comes from a wider blur).
// Borders clamp to the nearest pixel. Each invocation makes kRun consecutive outputs along the blur's
// direction from one sliding window, so a tap is one load for all of them: a CPU driver pays a
// gather per load and lane, which was most of this pass.
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Source { float source[]; };
layout(std430, binding = 1) writeonly buffer Target { float target[]; };
layout(push_constant) uniform Push { uint width; uint height; int radius; float sigma; uint vertical; } pc;

const int kRun = kBlurRun;  // gpu/shader_constants.h

float at(ivec2 q) {
    q = clamp(q, ivec2(0), ivec2(int(pc.width) - 1, int(pc.height) - 1));
    return source[uint(q.y) * pc.width + uint(q.x)];
}

void main() {
    ivec2 step = pc.vertical != 0u ? ivec2(0, 1) : ivec2(1, 0);
    ivec2 p = ivec2(gl_GlobalInvocationID.xy) * (ivec2(1) + (kRun - 1) * step);  // the first output
    if (p.x >= int(pc.width) || p.y >= int(pc.height)) return;
    // The weights exp(-i^2 / (2 sigma^2)) by recurrence: from tap i to i + 1 the weight is multiplied
    // by a^(2i + 1), a = exp(-1 / (2 sigma^2)), and that ratio by a^2 per tap. Three exp() per pixel
    // instead of one per tap, which a CPU driver pays a polynomial for (the orientation blur has ~35
    // taps); float's relative drift over the taps (~1e-6) cancels in the normalisation.
    float inv2s2 = 0.5 / (pc.sigma * pc.sigma);
    float r = float(pc.radius);
    float k = exp(-r * r * inv2s2);
    float ratio = exp((2.0 * r - 1.0) * inv2s2);
    float ratioStep = exp(-2.0 * inv2s2);
    // window[j] = source at p + (i + j) step for the current tap i.
    float window[kRun];
    for (int j = 0; j < kRun - 1; ++j) window[j + 1] = at(p + (j - pc.radius) * step);
    float sum[kRun];
    for (int j = 0; j < kRun; ++j) sum[j] = 0.0;
    float weight = 0.0;
    for (int i = -pc.radius; i <= pc.radius; ++i) {
        for (int j = 0; j < kRun - 1; ++j) window[j] = window[j + 1];
        window[kRun - 1] = at(p + (i + kRun - 1) * step);
        for (int j = 0; j < kRun; ++j) sum[j] += k * window[j];
        weight += k;
        k *= ratio;
        ratio *= ratioStep;
    }
    for (int j = 0; j < kRun; ++j) {
        ivec2 q = p + j * step;
        if (q.x < int(pc.width) && q.y < int(pc.height)) target[uint(q.y) * pc.width + uint(q.x)] = sum[j] / weight;
    }
}
