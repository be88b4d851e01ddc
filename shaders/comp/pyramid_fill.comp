#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1 step 2: a region with no tensor takes a radial-basis interpolation of the assigned
// regions in the 5x5 window around it, weights exp(-d / sigma) with d in regions. The weights come
// by squared distance (0..8) from the host: an exp and a square root per tap were most of what this
// pass cost a CPU driver.
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Raw { vec4 raw[]; };
layout(std430, binding = 1) writeonly buffer Filled { vec4 filled[]; };
layout(push_constant) uniform Push { uint offset; uint w; uint h; float weightAt[9]; } pc;  // by dx² + dy²

void main() {
    ivec2 r = ivec2(gl_GlobalInvocationID.xy);
    if (r.x >= int(pc.w) || r.y >= int(pc.h)) return;
    uint i = pc.offset + uint(r.y) * pc.w + uint(r.x);
    vec4 own = raw[i];
    if (own.z > 0.0) {
        filled[i] = own;
        return;
    }
    vec2 sum = vec2(0.0);
    float weight = 0.0;
    for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
            ivec2 q = r + ivec2(dx, dy);
            if (q.x < 0 || q.y < 0 || q.x >= int(pc.w) || q.y >= int(pc.h)) continue;
            vec4 n = raw[pc.offset + uint(q.y) * pc.w + uint(q.x)];
            if (n.z <= 0.0) continue;
            float k = pc.weightAt[dx * dx + dy * dy];
            sum += k * n.xy;
            weight += k;
        }
    }
    vec2 t = normalizedTensor(sum);
    filled[i] = weight > 0.0 && dot(t, t) > 0.0 ? vec4(t, 1.0, kFromFill) : vec4(0.0);
}
