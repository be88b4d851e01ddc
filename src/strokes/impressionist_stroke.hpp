// One brush stroke of the impressionist style (Litwinowicz 1997 §3.A): what is drawn once and kept
// for the stroke's life, and what is recomputed every frame.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "base/params.hpp"

namespace impasto {

// Coordinates are pixels with the origin at the top-left corner of pixel (0,0), so pixel centres sit at
// i + 0.5 (as in the curly style's anchors); angles are radians from +x towards +y (image y points down).
struct ImpressionistStroke {
    uint32_t id = 0;
    glm::vec2 centre{0.f};  // subpixel (§3.A: "stored as floating point numbers")
    // §3.A "Random Perturbations": drawn once, used every frame, so the animation does not jitter.
    float length = 0.f;
    float radius = 0.f;
    glm::vec3 dColour{0.f};  // dr, dg, db on the 0..255 scale
    float dIntensity = 1.f;
    float dAngle = 0.f;
    glm::vec2 dTurn{1.f, 0.f};  // (cos dAngle, sin dAngle), set with it (setAngleJitter)
    // Per frame.
    glm::vec2 direction{1.f, 0.f};  // (cos, sin) of the orientation + dAngle (strokeAngle)
    glm::vec2 end1{0.f};     // clipped end along +direction; may equal the centre (a disc is drawn)
    glm::vec2 end2{0.f};     // clipped end along -direction
    glm::vec3 colour{0.f};   // perturbed, clamped, in 0..1
    glm::vec3 sampledColour{-1.f};  // the running unperturbed colour (0..255); negative: never sampled
    glm::vec2 heading{0.f};         // the running field direction as (cos 2a, sin 2a); zero: never sampled
    float reach1 = -1.f, reach2 = -1.f;  // the running clipped half-lengths towards end1 / end2; < 0: never clipped
    float opacity = 1.f;  // as painted this frame: below 1 while a new stroke fades in (impressionist_stages)
};

// How a stroke's per-frame colour and orientation follow the video (not in the paper; see params.hpp's
// colourFollow and angleFollowDeg): a new sample within `follow` of the stroke's running value is blended
// into it with weight `weight`, so sensor noise does not make strokes flicker; a larger change, and a
// stroke's first sample, is the content changing and is taken at once.
struct Following {
    float follow = 0.f;
    float weight = 1.f;
};

// The stored perturbations of stroke `id`, from its own random stream of `seed`, so a stroke's look
// does not depend on how many strokes were made before it.
ImpressionistStroke makeStroke(uint32_t id, glm::vec2 centre, const ImpressionistParams& params, uint64_t seed);

// §3.A "Stroke Generation": centres every spacingPx in x and y (at spacing/2 + i*spacing), ids 0..n-1,
// returned in a seeded random drawing order (index 0 is drawn first, i.e. at the back).
std::vector<ImpressionistStroke> initialStrokes(int width, int height, const ImpressionistParams& params,
                                                uint64_t seed);

// Shuffles v in place with the seeded StrokeRng (Fisher-Yates), the same on every platform.
template <class T>
void seededShuffle(std::vector<T>& v, uint64_t seed, uint64_t purpose);

// The stroke's perturbation of its angle and the turn it makes, worked out once for the stroke's life.
inline void setAngleJitter(ImpressionistStroke& s, float dAngle) {
    s.dAngle = dAngle;
    s.dTurn = {std::cos(dAngle), std::sin(dAngle)};
}

// The direction at an angle (radians); the clipping and the drawn segment read it.
inline void setAngle(ImpressionistStroke& s, float angle) { s.direction = {std::cos(angle), std::sin(angle)}; }

// The angle of the stroke's direction, in (-pi, pi].
inline float strokeAngle(const ImpressionistStroke& s) { return std::atan2(s.direction.y, s.direction.x); }

// The segment the renderer draws: the clipped ends pushed endExtendPx further along the stroke (§3.A:
// drawing a little past the ends makes edges wander slightly, like a hand's).
void drawnEnds(const ImpressionistStroke& s, const ImpressionistParams& params, glm::vec2& a, glm::vec2& b);

}  // namespace impasto

#include "strokes/rng.hpp"

template <class T>
void impasto::seededShuffle(std::vector<T>& v, uint64_t seed, uint64_t purpose) {
    StrokeRng rng = StrokeRng::stream(seed, purpose, 0);
    for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.below(uint32_t(i))]);
}
