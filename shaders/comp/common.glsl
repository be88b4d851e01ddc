// Shared by every compute pass: the workgroup size and the constants the host shares
// (src/gpu/shader_constants.h), and the tensor helpers. A tensor is stored as (a, b) = P (cos 2θ, sin 2θ) (Chen 2011 eq. 5).
#ifndef IMPASTO_COMMON_GLSL
#define IMPASTO_COMMON_GLSL

#include "gpu/shader_constants.h"
layout(local_size_x = kLocalSize, local_size_y = kLocalSize, local_size_z = 1) in;

// A pyramid entry: xy = tensor, z = 1 when the entry holds a value, w = how it got it
// (0 none, 1 region's own edges, 2 filled from the 5x5 window, 3 pulled, 4 pushed from above).
const float kFromEdges = 1.0;
const float kFromFill = 2.0;
const float kFromPull = 3.0;
const float kFromPush = 4.0;

// Grey-scale intensity I(x, y) of a packed RGBA8 pixel (Rec. 601 weights), the gradient's input.
float luminanceOf(uint rgba) { return dot(unpackUnorm4x8(rgba).rgb, vec3(0.299, 0.587, 0.114)); }

vec2 normalizedTensor(vec2 t) {
    float len = length(t);
    return len > 1e-12 ? t / len : vec2(0.0);
}

#endif
