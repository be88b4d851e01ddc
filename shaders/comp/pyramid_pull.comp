#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1 step 2-3: Gaussian low-pass of the filled level and 2x subsampling into the next
// level up. The 4x4 binomial footprint (1 3 3 1)/8 per axis centres each parent over its 2x2
// children. Only entries that hold a value contribute.
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Filled { vec4 filled[]; };
layout(std430, binding = 1) buffer Raw { vec4 raw[]; };
layout(push_constant) uniform Push {
    uint childOffset; uint childW; uint childH;
    uint parentOffset; uint parentW; uint parentH;
} pc;

const float kTaps[4] = float[4](1.0, 3.0, 3.0, 1.0);

void main() {
    ivec2 r = ivec2(gl_GlobalInvocationID.xy);
    if (r.x >= int(pc.parentW) || r.y >= int(pc.parentH)) return;
    vec2 sum = vec2(0.0);
    float weight = 0.0;
    for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 4; ++i) {
            ivec2 c = 2 * r + ivec2(i - 1, j - 1);
            if (c.x < 0 || c.y < 0 || c.x >= int(pc.childW) || c.y >= int(pc.childH)) continue;
            vec4 n = filled[pc.childOffset + uint(c.y) * pc.childW + uint(c.x)];
            if (n.z <= 0.0) continue;
            float k = kTaps[i] * kTaps[j];
            sum += k * n.xy;
            weight += k;
        }
    }
    vec2 t = normalizedTensor(sum);
    raw[pc.parentOffset + uint(r.y) * pc.parentW + uint(r.x)] =
        weight > 0.0 && dot(t, t) > 0.0 ? vec4(t, 1.0, kFromPull) : vec4(0.0);
}
