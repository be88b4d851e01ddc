// The pull-push pyramid's steps for one entry (Chen 2011 §3.1), shared by the passes that run one
// level at a time (pyramid_fill, pyramid_pull, pyramid_push) and pyramid_top, which runs every step
// of the small top levels in one workgroup. The including shader defines which steps it takes
// (PYRAMID_FILL, PYRAMID_PULL, PYRAMID_PUSH) and declares the vec4 buffers they use, each holding
// every level (offsets from the host): `raw` (an entry's own or pulled value) for the fill, `filled`
// for all three.
#ifndef IMPASTO_PYRAMID_GLSL
#define IMPASTO_PYRAMID_GLSL

#ifdef PYRAMID_FILL
// Step 2: an entry with no tensor takes a radial-basis interpolation of the assigned entries in its
// 5x5 window ([row][column], the entry itself at [2][2]); weightAt[dx² + dy²] = exp(-d / sigma).
vec4 fillFrom(vec4 window[5][5], float weightAt[9]) {
    vec4 own = window[2][2];
    if (own.z > 0.0) return own;
    vec2 sum = vec2(0.0);
    float weight = 0.0;
    for (int dy = -2; dy <= 2; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
            vec4 n = window[dy + 2][dx + 2];
            if (n.z <= 0.0) continue;
            float w = weightAt[dx * dx + dy * dy];
            sum += w * n.xy;
            weight += w;
        }
    }
    vec2 t = normalizedTensor(sum);
    return weight > 0.0 && dot(t, t) > 0.0 ? vec4(t, 1.0, kFromFill) : vec4(0.0);
}

// The raw entry at (x, y) of a level, or no value outside it.
vec4 rawEntry(uint offset, ivec2 size, int x, int y) {
    if (x < 0 || y < 0 || x >= size.x || y >= size.y) return vec4(0.0);
    return raw[offset + uint(y * size.x + x)];
}
#endif

#ifdef PYRAMID_PULL
// Steps 2-3: parent r of a filled child level, a Gaussian low-pass and 2x subsampling. The 4x4
// binomial footprint (1 3 3 1)/8 per axis centres each parent over its 2x2 children; only entries
// that hold a value contribute.
vec4 pulledAt(uint childOffset, ivec2 childSize, ivec2 r) {
    const float kTaps[4] = float[4](1.0, 3.0, 3.0, 1.0);
    vec2 sum = vec2(0.0);
    float weight = 0.0;
    for (int j = 0; j < 4; ++j) {
        for (int i = 0; i < 4; ++i) {
            ivec2 c = 2 * r + ivec2(i - 1, j - 1);
            if (c.x < 0 || c.y < 0 || c.x >= childSize.x || c.y >= childSize.y) continue;
            vec4 n = filled[childOffset + uint(c.y * childSize.x + c.x)];
            if (n.z <= 0.0) continue;
            float k = kTaps[i] * kTaps[j];
            sum += k * n.xy;
            weight += k;
        }
    }
    vec2 t = normalizedTensor(sum);
    return weight > 0.0 && dot(t, t) > 0.0 ? vec4(t, 1.0, kFromPull) : vec4(0.0);
}
#endif

#ifdef PYRAMID_PUSH
// The tensor at (x, y) of a level, clamped to its border.
vec2 clampedAt(uint offset, ivec2 size, int x, int y) {
    return filled[offset + uint(clamp(y, 0, size.y - 1) * size.x + clamp(x, 0, size.x - 1))].xy;
}

// The lookup: entry r of a child level still without a tensor takes the value of the level above
// (bilinear between parents), which the push from the top has already made dense.
void pushInto(uint childOffset, ivec2 childSize, uint parentOffset, ivec2 parentSize, ivec2 r) {
    uint i = childOffset + uint(r.y * childSize.x + r.x);
    if (filled[i].z > 0.0) return;
    // Child centre in parent coordinates: parents sit at 2p + 0.5 in child units.
    vec2 f = (vec2(r) + 0.5) * 0.5 - 0.5;
    ivec2 p = ivec2(floor(f));
    vec2 t = f - vec2(p);
    vec2 a = mix(clampedAt(parentOffset, parentSize, p.x, p.y), clampedAt(parentOffset, parentSize, p.x + 1, p.y), t.x);
    vec2 b = mix(clampedAt(parentOffset, parentSize, p.x, p.y + 1),
                 clampedAt(parentOffset, parentSize, p.x + 1, p.y + 1), t.x);
    filled[i] = vec4(mix(a, b, t.y), 1.0, kFromPush);
}
#endif

#endif
