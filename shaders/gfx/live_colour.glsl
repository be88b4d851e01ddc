// Live colours (a host engine's pipelined mode): stroke shapes come from an earlier frame, their
// colours from this one, sampled on the GPU at each stroke's colour point.
#ifndef IMPASTO_LIVE_COLOUR_GLSL
#define IMPASTO_LIVE_COLOUR_GLSL

layout(binding = 2) uniform sampler2D frameColour;

// Set at pipeline creation, not per draw: a CPU driver runs a branch's fetches for every vertex even
// where a uniform value skips it, and five taps a vertex cost the painting a good part of its time.
layout(constant_id = 5) const bool kLiveColour = false;

vec2 colourPoint(uint packed) { return vec2(float(packed & 0xFFFFu), float(packed >> 16)) * 0.25; }

// The frame's colour around p (pixels), averaged over a cross of taps `spread` pixels out: the CPU
// samples a blurred reference, and one bilinear tap would carry the frame's noise into the stroke.
vec3 liveColour(vec2 p, float spread) {
    vec2 texel = 1.0 / pc.viewport;
    vec3 sum = textureLod(frameColour, p * texel, 0.0).rgb;
    sum += textureLod(frameColour, (p + vec2(spread, 0.0)) * texel, 0.0).rgb;
    sum += textureLod(frameColour, (p - vec2(spread, 0.0)) * texel, 0.0).rgb;
    sum += textureLod(frameColour, (p + vec2(0.0, spread)) * texel, 0.0).rgb;
    sum += textureLod(frameColour, (p - vec2(0.0, spread)) * texel, 0.0).rgb;
    return sum / 5.0;
}

#endif
