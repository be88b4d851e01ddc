#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1 step 1: sums over grid regions of the pixel tensors (a, b), the edge magnitude P
// and the count of pixels above the threshold. Used for the pyramid base and for every layer's
// detail classes. Regions at the right and bottom borders may be partial.
#include "common.glsl"

layout(std430, binding = 0) readonly buffer PixelTensor { vec4 pixelTensor[]; };
layout(std430, binding = 1) writeonly buffer Sums { vec4 sums[]; };  // sum a, sum b, sum P, edge pixels
layout(push_constant) uniform Push {
    uint width; uint height; uint regionPx; uint regionsX; uint regionsY; uint offset;
} pc;

void main() {
    uvec2 r = gl_GlobalInvocationID.xy;
    if (r.x >= pc.regionsX || r.y >= pc.regionsY) return;
    uvec2 start = r * pc.regionPx;
    uvec2 stop = min(start + pc.regionPx, uvec2(pc.width, pc.height));
    vec4 s = vec4(0.0);
    for (uint y = start.y; y < stop.y; ++y)
        for (uint x = start.x; x < stop.x; ++x) s += pixelTensor[y * pc.width + x];
    sums[pc.offset + r.y * pc.regionsX + r.x] = s;
}
