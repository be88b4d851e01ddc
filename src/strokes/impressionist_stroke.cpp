#include "strokes/impressionist_stroke.hpp"

#include <cmath>

#include <glm/geometric.hpp>

#include "base/error.hpp"
#include "strokes/rng.hpp"

namespace impasto {

namespace {

constexpr uint64_t kPurposePerturb = 0x1A9E55ull;  // stream ids; any fixed distinct numbers
constexpr uint64_t kPurposeOrder = 0x0D3E2ull;

float between(StrokeRng& rng, float lo, float hi) { return lo + (hi - lo) * rng.uniform01(); }

}  // namespace

ImpressionistStroke makeStroke(uint32_t id, glm::vec2 centre, const ImpressionistParams& p, uint64_t seed) {
    StrokeRng rng = StrokeRng::stream(seed, kPurposePerturb, id);
    ImpressionistStroke s;
    s.id = id;
    s.centre = centre;
    // §3.A: length and radius in the user's ranges (Table 1); colour +-15, intensity x[.85, 1.15], angle +-15°.
    s.length = between(rng, p.lengthMin, p.lengthMax);
    s.radius = between(rng, p.radiusMin, p.radiusMax);
    for (int c = 0; c < 3; ++c) s.dColour[c] = between(rng, -p.colourJitter, p.colourJitter);
    s.dIntensity = between(rng, p.intensityMin, p.intensityMax);
    const float jitter = p.angleJitterDeg * float(M_PI / 180.0);
    setAngleJitter(s, between(rng, -jitter, jitter));
    s.end1 = s.end2 = centre;
    return s;
}

std::vector<ImpressionistStroke> initialStrokes(int width, int height, const ImpressionistParams& p,
                                                uint64_t seed) {
    if (width <= 0 || height <= 0) throw Error("impressionist strokes: empty frame");
    if (!(p.spacingPx >= 1.f)) throw UsageError("impressionist strokes: spacingPx must be >= 1");
    const int nx = int(std::ceil(float(width) / p.spacingPx - 1e-4f));
    const int ny = int(std::ceil(float(height) / p.spacingPx - 1e-4f));
    std::vector<ImpressionistStroke> strokes;
    strokes.reserve(size_t(nx) * size_t(ny));
    uint32_t id = 0;
    for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
            glm::vec2 c{(float(x) + 0.5f) * p.spacingPx, (float(y) + 0.5f) * p.spacingPx};
            c = glm::min(c, glm::vec2(float(width), float(height)) - 0.25f);
            strokes.push_back(makeStroke(id++, c, p, seed));
        }
    // §3.A: random drawing order breaks up the grid's spatial coherence.
    seededShuffle(strokes, seed, kPurposeOrder);
    return strokes;
}

void drawnEnds(const ImpressionistStroke& s, const ImpressionistParams& p, glm::vec2& a, glm::vec2& b) {
    // end1 lies along +direction from the centre and end2 along -direction (see impressionist_clipping.hpp).
    a = s.end1 + s.direction * p.endExtendPx;
    b = s.end2 - s.direction * p.endExtendPx;
}

}  // namespace impasto
