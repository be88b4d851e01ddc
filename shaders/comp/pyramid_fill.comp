#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1 step 2: a region with no tensor takes a radial-basis interpolation of the assigned
// regions in the 5x5 window around it, weights exp(-d / sigma) with d in regions. The weights come
// by squared distance (0..8) from the host: an exp and a square root per tap were most of what this
// pass cost a CPU driver.
//
// Each invocation fills kRun regions down one column from a window that slides with it: five loads a
// region instead of up to twenty-five, for a CPU driver pays a gather per load and lane.
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Raw { vec4 raw[]; };
layout(std430, binding = 1) writeonly buffer Filled { vec4 filled[]; };
layout(push_constant) uniform Push { uint offset; uint w; uint h; float weightAt[9]; } pc;  // by dx² + dy²

const int kRun = 8;  // regions per invocation: must match kFillRun in gpu_tensor_field.cpp

// The entry at q, or no value outside the level.
vec4 entry(int x, int y) {
    if (x < 0 || y < 0 || x >= int(pc.w) || y >= int(pc.h)) return vec4(0.0);
    return raw[pc.offset + uint(y) * pc.w + uint(x)];
}

void main() {
    int x = int(gl_GlobalInvocationID.x), y0 = int(gl_GlobalInvocationID.y) * kRun;
    if (x >= int(pc.w) || y0 >= int(pc.h)) return;
    vec4 window[5][5];  // [row][column]: rows y - 2 .. y + 2, columns x - 2 .. x + 2
    for (int j = 1; j < 5; ++j)
        for (int i = 0; i < 5; ++i) window[j][i] = entry(x + i - 2, y0 + j - 3);
    for (int k = 0; k < kRun; ++k) {
        int y = y0 + k;
        if (y >= int(pc.h)) break;
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 5; ++i) window[j][i] = window[j + 1][i];
        for (int i = 0; i < 5; ++i) window[4][i] = entry(x + i - 2, y + 2);
        uint at = pc.offset + uint(y) * pc.w + uint(x);
        vec4 own = window[2][2];
        if (own.z > 0.0) {
            filled[at] = own;
            continue;
        }
        vec2 sum = vec2(0.0);
        float weight = 0.0;
        for (int dy = -2; dy <= 2; ++dy) {
            for (int dx = -2; dx <= 2; ++dx) {
                vec4 n = window[dy + 2][dx + 2];
                if (n.z <= 0.0) continue;
                float k = pc.weightAt[dx * dx + dy * dy];
                sum += k * n.xy;
                weight += k;
            }
        }
        vec2 t = normalizedTensor(sum);
        filled[at] = weight > 0.0 && dot(t, t) > 0.0 ? vec4(t, 1.0, kFromFill) : vec4(0.0);
    }
}
