#version 450
#extension GL_GOOGLE_include_directive : require
// Chen 2011 §3.1 on the pyramid's small top levels (the lowest of them and every level above it, to
// 1x1): fill and pull level by level, then push from the top back down to the lowest, all in one
// workgroup with a barrier between steps. A pass per level and step would cost a dispatch and a
// barrier each, more than a CPU driver spends on these levels' work itself.
#include "common.glsl"

layout(std430, binding = 0) coherent buffer Raw { vec4 raw[]; };
layout(std430, binding = 1) coherent buffer Filled { vec4 filled[]; };
#define PYRAMID_FILL
#define PYRAMID_PULL
#define PYRAMID_PUSH
#include "pyramid.glsl"
layout(push_constant) uniform Push {
    uint offset; uint w; uint h;  // the lowest level this pass takes
    uint levels;                  // it and those above, each half the size (rounding up) to 1x1
    float weightAt[9];            // the fill's, by dx² + dy²
} pc;

// Levels from the lowest up: a level of n entries has at most log2(n) + 1 (256 entries: 9).
const uint kMaxLevels = 16;
const uint kInvocations = uint(kLocalSize * kLocalSize);

// The writes of every invocation seen by every other before the next step.
void step() {
    memoryBarrierBuffer();
    barrier();
}

void main() {
    uint me = gl_LocalInvocationIndex;
    uint offsets[kMaxLevels];
    ivec2 sizes[kMaxLevels];
    offsets[0] = pc.offset;
    sizes[0] = ivec2(pc.w, pc.h);
    for (uint k = 0; k < pc.levels; ++k) {
        uint offset = offsets[k];
        ivec2 size = sizes[k];
        for (uint i = me; i < uint(size.x * size.y); i += kInvocations) {
            ivec2 r = ivec2(int(i) % size.x, int(i) / size.x);
            vec4 window[5][5];
            for (int j = 0; j < 5; ++j)
                for (int c = 0; c < 5; ++c) window[j][c] = rawEntry(offset, size, r.x + c - 2, r.y + j - 2);
            filled[offset + i] = fillFrom(window, pc.weightAt);
        }
        step();
        if (k + 1 == pc.levels) break;
        offsets[k + 1] = offset + uint(size.x * size.y);
        sizes[k + 1] = (size + 1) / 2;
        ivec2 up = sizes[k + 1];
        for (uint i = me; i < uint(up.x * up.y); i += kInvocations)
            raw[offsets[k + 1] + i] = pulledAt(offset, size, ivec2(int(i) % up.x, int(i) / up.x));
        step();
    }
    for (uint k = pc.levels - 1; k-- > 0;) {
        ivec2 size = sizes[k];
        for (uint i = me; i < uint(size.x * size.y); i += kInvocations)
            pushInto(offsets[k], size, offsets[k + 1], sizes[k + 1], ivec2(int(i) % size.x, int(i) / size.x));
        step();
    }
}
