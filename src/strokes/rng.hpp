// A small seeded random source whose output is fixed by this file alone, so that the same seed
// plans the same strokes on every compiler and platform (the <random> distributions are not).
#pragma once

#include <cstdint>

#include <glm/vec2.hpp>

namespace impasto {

// SplitMix64 (Steele, Lea, Flood 2014): one 64-bit state, good enough statistics for jitter,
// ordering and brush choice, and trivially reproducible.
class StrokeRng {
public:
    explicit StrokeRng(uint64_t seed) : state_(seed) {}

    // A stream per (seed, purpose, index) so that, e.g., layer 2's jitter does not change when
    // layer 1 happens to draw one more number.
    static StrokeRng stream(uint64_t seed, uint64_t purpose, uint64_t index) {
        StrokeRng mix(seed ^ (purpose * 0xD1B54A32D192ED03ull));
        mix.state_ ^= mix.next() + index * 0x9E3779B97F4A7C15ull;
        return StrokeRng(mix.next());
    }

    uint64_t next() {
        uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }

    // [0, 1) with 24 bits: exactly representable in a float, so no rounding up to 1.
    float uniform01() { return float(next() >> 40) * (1.0f / 16777216.0f); }

    // [0, n) for n > 0; the modulo bias is below 2^-40 for any n a planner meets.
    uint32_t below(uint32_t n) { return uint32_t(next() % n); }

private:
    uint64_t state_;
};

// The deliberate hand-made jitter (--boil) of stroke `id` in frame `frame`: uniform in [-px, px]² and
// new every frame, from the stroke's own stream, so it is the same in both styles and on every platform.
inline glm::vec2 boilJitter(uint64_t seed, uint32_t id, int frame, float px) {
    constexpr uint64_t kBoilPurpose = 4;
    StrokeRng r = StrokeRng::stream(seed, kBoilPurpose, (uint64_t(id) << 24) ^ uint64_t(frame));
    const float x = 2.f * r.uniform01() - 1.f;
    return glm::vec2(x, 2.f * r.uniform01() - 1.f) * px;
}

}  // namespace impasto
