// Chen 2011 §3.4 directly: a carried stroke's shape blended with its fresh trace (blendShapes), and a
// carried shape grown along a trace that reaches further (extendShape).
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "strokes/stroke_reshape.hpp"

namespace impasto {
namespace {

std::vector<glm::vec2> line(glm::vec2 from, glm::vec2 to, size_t n) {
    std::vector<glm::vec2> p;
    for (size_t i = 0; i < n; ++i) p.push_back(from + (to - from) * (float(i) / float(n - 1)));
    return p;
}

// The largest distance from a point of `shape` to the polyline `target`.
float farthestFrom(const std::vector<glm::vec2>& shape, const std::vector<glm::vec2>& target) {
    float worst = 0.f;
    for (glm::vec2 p : shape) {
        float best = 1e30f;
        for (size_t i = 0; i + 1 < target.size(); ++i) {
            const glm::vec2 a = target[i], d = target[i + 1] - a;
            const float t = glm::clamp(glm::dot(p - a, d) / std::max(1e-12f, glm::dot(d, d)), 0.f, 1.f);
            best = std::min(best, glm::length(p - (a + d * t)));
        }
        worst = std::max(worst, best);
    }
    return worst;
}

TEST(Reshape, PlainBlendAveragesShapesPointByPoint) {
    const auto previous = line({0, 0}, {10, 0}, 5), current = line({0, 2}, {10, 2}, 7);
    const auto blended = blendShapes(previous, current, 0.5f);
    ASSERT_EQ(blended.size(), 7u) << "the larger control-point count";
    for (glm::vec2 p : blended) EXPECT_NEAR(p.y, 1.0f, 1e-4f);
    EXPECT_NEAR(blended.front().x, 0.f, 1e-4f);
    EXPECT_NEAR(blended.back().x, 10.f, 1e-4f);
    // The weight is the previous shape's: 0.8 keeps it closer.
    for (glm::vec2 p : blendShapes(previous, current, 0.8f)) EXPECT_NEAR(p.y, 0.4f, 1e-4f);
}

TEST(Reshape, LengthAndShapeBlendApart) {
    // The fresh trace runs along the same line but twice as far: the form stays straight, the length
    // blends to 0.5 x 10 + 0.5 x 20.
    const auto previous = line({0, 0}, {10, 0}, 5), current = line({0, 0}, {20, 0}, 5);
    const auto blended = blendShapes(previous, current, 0.5f);
    EXPECT_NEAR(polylineLength(blended), 15.f, 1e-3f);
    for (glm::vec2 p : blended) EXPECT_NEAR(p.y, 0.f, 1e-5f);
}

TEST(Reshape, ToleranceLeavesNoiseAloneAndFollowsRealChange) {
    const auto previous = line({0, 0}, {10, 0}, 6);
    // Sensor noise: a trace 0.05 px off barely moves the carried form.
    const auto noisy = blendShapes(previous, line({0, 0.05f}, {10, 0.05f}, 6), 0.5f, 0.5f);
    EXPECT_LT(farthestFrom(noisy, previous), 0.002f);
    // A clear change (3 px, six tolerances) blends as the plain average does.
    const auto moved = blendShapes(previous, line({0, 3}, {10, 3}, 6), 0.5f, 0.5f);
    for (glm::vec2 p : moved) EXPECT_NEAR(p.y, 1.5f, 1e-3f);
    // And tolerance 0 is the paper's plain blend even for a tiny difference.
    for (glm::vec2 p : blendShapes(previous, line({0, 0.05f}, {10, 0.05f}, 6), 0.5f, 0.f)) EXPECT_NEAR(p.y, 0.025f, 1e-4f);
}

TEST(Reshape, ExtendKeepsTheCarriedShapeAndGrowsAlongTheTrace) {
    // The carried shape bends; the fresh trace is straight, half a pixel off, and reaches to 20 px.
    const std::vector<glm::vec2> previous{{0, 0}, {5, 0}, {10, 1}};
    const auto current = line({0, 0.5f}, {20, 0.5f}, 11);
    const float carried = polylineLength(previous);
    const auto grown = extendShape(previous, current, carried + 5.f);
    EXPECT_NEAR(polylineLength(grown), carried + 5.f, 1e-3f);
    ASSERT_GE(grown.size(), previous.size() + 1);
    for (size_t i = 0; i < previous.size(); ++i) EXPECT_NEAR(glm::length(grown[i] - previous[i]), 0.f, 1e-4f) << i;
    // The growth is the trace's own direction (here +x), joined on at the carried end.
    const glm::vec2 growth = grown.back() - previous.back();
    EXPECT_NEAR(growth.y, 0.f, 1e-3f);
    EXPECT_GT(growth.x, 4.9f);
    // Asked for no more than the carried length, the shape is the carried one.
    EXPECT_LT(farthestFrom(extendShape(previous, current, carried), previous), 1e-4f);
}

TEST(Reshape, ResamplingSpacesPointsEvenly) {
    const std::vector<glm::vec2> bent{{0, 0}, {3, 0}, {3, 4}};  // 7 px in all
    const auto r = resamplePolyline(bent, 8);
    ASSERT_EQ(r.size(), 8u);
    for (size_t i = 1; i < r.size(); ++i) EXPECT_NEAR(glm::length(r[i] - r[i - 1]), 1.f, 0.3f) << i;
    EXPECT_NEAR(glm::length(r.back() - glm::vec2(3, 4)), 0.f, 1e-4f);
    // One point, or no length, repeats the first point.
    for (glm::vec2 p : resamplePolyline({{2, 2}}, 3)) EXPECT_EQ(p, glm::vec2(2, 2));
}

}  // namespace
}  // namespace impasto
