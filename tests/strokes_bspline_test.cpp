// The curly stroke's B-spline and its tessellation (Chen 2011 §3.3).
#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>
#include <gtest/gtest.h>

#include "strokes/bspline.hpp"

using namespace impasto;

namespace {

// A wandering path like a traced stroke: steps of `step` px, turning a little each time.
std::vector<glm::vec2> wanderingPath(int n, float step = 8.f, float turnDeg = 17.f) {
    std::vector<glm::vec2> c{{31.f, 47.f}};
    float angle = 0.3f;
    for (int i = 0; i < n; ++i) {
        angle += glm::radians(turnDeg) * (i % 3 == 2 ? -1.f : 1.f);
        c.push_back(c.back() + step * glm::vec2(std::cos(angle), std::sin(angle)));
    }
    return c;
}

float distanceToPolyline(glm::vec2 p, const std::vector<CurveSample>& line) {
    float best = INFINITY;
    for (size_t i = 1; i < line.size(); ++i) {
        glm::vec2 a = line[i - 1].position, ab = line[i].position - a;
        float len2 = glm::dot(ab, ab);
        float t = len2 > 0.f ? std::clamp(glm::dot(p - a, ab) / len2, 0.f, 1.f) : 0.f;
        best = std::min(best, glm::distance(p, a + t * ab));
    }
    return best;
}

// The true curve, far denser than anything the tessellators use.
std::vector<glm::vec2> denseReference(const std::vector<glm::vec2>& controls, int perSegment = 256) {
    std::vector<glm::vec2> padded = paddedControlPoints(controls), out;
    for (int s = 0; s < segmentCount(controls.size()); ++s)
        for (int j = 0; j <= perSegment; ++j)
            out.push_back(evaluateSegment(padded, s, float(j) / float(perSegment)));
    return out;
}

void expectUnitTangents(const std::vector<CurveSample>& samples) {
    for (const CurveSample& s : samples) {
        ASSERT_TRUE(std::isfinite(s.tangent.x) && std::isfinite(s.tangent.y));
        EXPECT_NEAR(glm::length(s.tangent), 1.f, 1e-4f);
    }
}

}  // namespace

TEST(BSpline, PaddingTriplesTheEnds) {
    std::vector<glm::vec2> c{{0, 0}, {1, 0}, {2, 0}, {3, 0}};
    std::vector<glm::vec2> p = paddedControlPoints(c);
    ASSERT_EQ(p.size(), c.size() + 4);
    EXPECT_EQ(p[0], c[0]);
    EXPECT_EQ(p[1], c[0]);
    EXPECT_EQ(p[2], c[0]);
    EXPECT_EQ(p[3], c[1]);
    EXPECT_EQ(p[p.size() - 3], c[3]);
    EXPECT_EQ(p.back(), c[3]);
    EXPECT_EQ(segmentCount(c.size()), 5);  // n + 2 with n = 3
    EXPECT_TRUE(paddedControlPoints({}).empty());
}

TEST(BSpline, InterpolatesBothEndsExactly) {
    for (int n : {1, 2, 3, 7, 15}) {
        std::vector<glm::vec2> c = wanderingPath(n);
        std::vector<glm::vec2> p = paddedControlPoints(c);
        EXPECT_EQ(evaluateSegment(p, 0, 0.f), c.front()) << n;
        EXPECT_EQ(evaluateSegment(p, segmentCount(c.size()) - 1, 1.f), c.back()) << n;
        for (const auto& samples : {sampleFixed(c), sampleAdaptive(c, 0.35f, 48.f)}) {
            EXPECT_EQ(samples.front().position, c.front()) << n;
            EXPECT_EQ(samples.back().position, c.back()) << n;
        }
    }
}

TEST(BSpline, SegmentsJoinContinuously) {
    std::vector<glm::vec2> c = wanderingPath(6);
    std::vector<glm::vec2> p = paddedControlPoints(c);
    for (int s = 0; s + 1 < segmentCount(c.size()); ++s) {
        EXPECT_LT(glm::distance(evaluateSegment(p, s, 1.f), evaluateSegment(p, s + 1, 0.f)), 1e-4f);
        EXPECT_LT(glm::distance(evaluateSegmentDerivative(p, s, 1.f),
                                evaluateSegmentDerivative(p, s + 1, 0.f)), 1e-3f);
    }
    // Triple knots: the curve stops moving at its ends.
    EXPECT_LT(glm::length(evaluateSegmentDerivative(p, 0, 0.f)), 1e-5f);
}

TEST(BSpline, FixedSamplingHasFourSamplesPerSegment) {
    for (int n : {1, 2, 4, 10, 16}) {
        std::vector<glm::vec2> c = wanderingPath(n);
        std::vector<CurveSample> s = sampleFixed(c);
        ASSERT_EQ(s.size(), size_t(4 * (n + 2) + 1)) << n;  // 4(n + 2) subcurves
        std::vector<glm::vec2> p = paddedControlPoints(c);
        for (int seg = 0; seg < n + 2; ++seg)
            for (int q = 0; q < 4; ++q)
                EXPECT_LT(glm::distance(s[size_t(4 * seg + q)].position,
                                        evaluateSegment(p, seg, 0.25f * float(q))), 1e-4f);
        expectUnitTangents(s);
    }
}

TEST(BSpline, ArcLengthGrowsAndMatchesTheCurve) {
    std::vector<glm::vec2> c = wanderingPath(9);
    std::vector<glm::vec2> ref = denseReference(c);
    float length = 0.f;
    for (size_t i = 1; i < ref.size(); ++i) length += glm::distance(ref[i - 1], ref[i]);
    for (const auto& s : {sampleFixed(c), sampleAdaptive(c, 0.35f, 48.f)}) {
        EXPECT_EQ(s.front().arcLength, 0.f);
        for (size_t i = 1; i < s.size(); ++i) {
            EXPECT_GE(s[i].arcLength, s[i - 1].arcLength);
            // No sample is farther along the curve than the curve is long between them.
            EXPECT_GE(s[i].arcLength - s[i - 1].arcLength + 1e-3f,
                      glm::distance(s[i].position, s[i - 1].position));
        }
        EXPECT_NEAR(s.back().arcLength, length, 0.01f * length);
    }
}

TEST(BSpline, TangentsFollowTheCurveEvenAtTheTripleKnots) {
    std::vector<glm::vec2> c{{10, 10}, {20, 10}, {30, 14}, {38, 22}};
    for (const auto& s : {sampleFixed(c), sampleAdaptive(c, 0.35f, 48.f)}) {
        expectUnitTangents(s);
        EXPECT_GT(glm::dot(s.front().tangent, glm::normalize(c[1] - c[0])), 0.99f);
        EXPECT_GT(glm::dot(s.back().tangent, glm::normalize(c[3] - c[2])), 0.95f);
        for (size_t i = 1; i < s.size(); ++i) {
            glm::vec2 chord = s[i].position - s[i - 1].position;
            EXPECT_GT(glm::dot(s[i].tangent, chord), 0.f);
        }
    }
}

TEST(BSpline, DegenerateCurvesGiveFiniteSamples) {
    std::vector<glm::vec2> one{{5, 6}};
    for (const auto& s : {sampleFixed(one), sampleAdaptive(one, 0.35f, 48.f)}) {
        ASSERT_EQ(s.size(), 2u);  // one zero-length quad: the painter's caps make it a dab
        EXPECT_EQ(s[0].position, one[0]);
        EXPECT_EQ(s[1].position, one[0]);
        expectUnitTangents(s);
    }
    std::vector<glm::vec2> still(5, glm::vec2(3, 4));
    std::vector<CurveSample> fixed = sampleFixed(still);
    EXPECT_EQ(fixed.size(), size_t(4 * (4 + 2) + 1));
    expectUnitTangents(fixed);
    std::vector<CurveSample> adaptive = sampleAdaptive(still, 0.35f, 48.f);
    EXPECT_EQ(adaptive.size(), 2u);
    expectUnitTangents(adaptive);
    EXPECT_EQ(adaptive.back().arcLength, 0.f);
    // A stroke that doubles back on itself.
    std::vector<glm::vec2> back{{0, 0}, {8, 0}, {0, 0}};
    expectUnitTangents(sampleFixed(back));
    expectUnitTangents(sampleAdaptive(back, 0.35f, 48.f));
    EXPECT_TRUE(sampleFixed({}).empty());
    EXPECT_TRUE(sampleAdaptive({}, 0.35f, 48.f).empty());
}

TEST(BSpline, AdaptiveUsesOneQuadForAStraightStroke) {
    std::vector<glm::vec2> line;
    for (int i = 0; i < 5; ++i) line.push_back(glm::vec2(12, 30) + float(i) * glm::vec2(6, 4.5f));
    std::vector<CurveSample> s = sampleAdaptive(line, 0.35f, 48.f);
    ASSERT_EQ(s.size(), 2u);
    EXPECT_EQ(s[0].position, line.front());
    EXPECT_EQ(s[1].position, line.back());
    EXPECT_NEAR(glm::dot(s[0].tangent, glm::vec2(0.8f, 0.6f)), 1.f, 1e-4f);
}

TEST(BSpline, AdaptiveCapsTheQuadLength) {
    std::vector<glm::vec2> line;
    for (int i = 0; i < 16; ++i) line.push_back(glm::vec2(float(i) * 8.f, 20.f));  // 120 px
    std::vector<CurveSample> s = sampleAdaptive(line, 0.35f, 48.f);
    EXPECT_GE(s.size(), 4u);
    for (size_t i = 1; i < s.size(); ++i)
        EXPECT_LE(glm::distance(s[i].position, s[i - 1].position), 48.f + 1e-3f);
}

TEST(BSpline, AdaptiveFollowsCurvesWithinTolerance) {
    for (float tol : {0.1f, 0.35f, 1.f}) {
        for (float step : {2.5f, 8.f}) {
            std::vector<glm::vec2> c = wanderingPath(12, step, 25.f);
            std::vector<CurveSample> s = sampleAdaptive(c, tol, 48.f);
            EXPECT_GT(s.size(), 2u);
            EXPECT_LT(s.size(), sampleFixed(c).size() + 1) << "never denser than needed here";
            float worst = 0.f;
            for (glm::vec2 p : denseReference(c)) worst = std::max(worst, distanceToPolyline(p, s));
            // Tolerance holds against the dense sampling; the dense chords themselves add a
            // few hundredths of a pixel.
            EXPECT_LE(worst, tol + 0.05f) << "tol " << tol << " step " << step;
            expectUnitTangents(s);
        }
    }
    // Tighter tolerance, more quads.
    std::vector<glm::vec2> c = wanderingPath(12, 8.f, 25.f);
    EXPECT_GT(sampleAdaptive(c, 0.1f, 48.f).size(), sampleAdaptive(c, 1.f, 48.f).size());
}

TEST(BSpline, OutParameterOverloadsReuseTheBuffer) {
    std::vector<CurveSample> out;
    sampleAdaptive(wanderingPath(10), 0.35f, 48.f, out);
    size_t n = out.size();
    sampleAdaptive(wanderingPath(10), 0.35f, 48.f, out);
    EXPECT_EQ(out.size(), n);  // cleared, not appended
    sampleFixed(wanderingPath(3), out);
    EXPECT_EQ(out.size(), size_t(4 * 5 + 1));
}
