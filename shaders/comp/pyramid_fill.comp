#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1 step 2 for one level: every region with no tensor takes a radial-basis
// interpolation of the assigned regions around it (pyramid.glsl). The weights come by squared
// distance from the host rather than as an exp and a square root per tap, which a CPU driver pays a
// polynomial for.
//
// Each invocation fills kRun regions down one column from a window that slides with it: five loads a
// region instead of up to twenty-five, for a CPU driver pays a gather per load and lane.
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Raw { vec4 raw[]; };
layout(std430, binding = 1) writeonly buffer Filled { vec4 filled[]; };
#define PYRAMID_FILL
#include "pyramid.glsl"
layout(push_constant) uniform Push { uint offset; uint w; uint h; float weightAt[9]; } pc;  // by dx² + dy²

const int kRun = kFillRun;  // regions per invocation (gpu/shader_constants.h)

void main() {
    int x = int(gl_GlobalInvocationID.x), y0 = int(gl_GlobalInvocationID.y) * kRun;
    ivec2 size = ivec2(pc.w, pc.h);
    if (x >= size.x || y0 >= size.y) return;
    vec4 window[5][5];  // [row][column]: rows y - 2 .. y + 2, columns x - 2 .. x + 2
    for (int j = 1; j < 5; ++j)
        for (int i = 0; i < 5; ++i) window[j][i] = rawEntry(pc.offset, size, x + i - 2, y0 + j - 3);
    for (int k = 0; k < kRun; ++k) {
        int y = y0 + k;
        if (y >= size.y) break;
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 5; ++i) window[j][i] = window[j + 1][i];
        for (int i = 0; i < 5; ++i) window[4][i] = rawEntry(pc.offset, size, x + i - 2, y + 2);
        filled[pc.offset + uint(y * size.x + x)] = fillFrom(window, pc.weightAt);
    }
}
