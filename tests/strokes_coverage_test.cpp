// The "painted" bookkeeping of one layer (Chen 2011 §3.3) against a brute-force recount.
#include <algorithm>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "strokes/coverage_grid.hpp"
#include "strokes/curly_planner.hpp"
#include "strokes/rng.hpp"

using namespace impasto;

namespace {

float distanceToSegment(glm::vec2 p, glm::vec2 a, glm::vec2 b) {
    glm::vec2 ab = b - a;
    float len2 = glm::dot(ab, ab);
    float t = len2 > 0.f ? std::clamp(glm::dot(p - a, ab) / len2, 0.f, 1.f) : 0.f;
    return glm::distance(p, a + t * ab);
}

}  // namespace

TEST(CoverageGrid, CellsAndCentresFollowTheImage) {
    CoverageGrid g(101, 50, 2.f, 20.f);  // odd width: the last column is cut to 1 px
    EXPECT_EQ(g.width(), 51);
    EXPECT_EQ(g.height(), 25);
    EXPECT_EQ(g.centre(0, 0), glm::vec2(1, 1));
    EXPECT_EQ(g.centre(50, 24), glm::vec2(100.5f, 49));
    EXPECT_EQ(g.layerWidth(), 6);
    EXPECT_EQ(g.layerHeight(), 3);
    EXPECT_FALSE(g.complete());
    EXPECT_EQ(g.layerCellPainted(0, 0), 0.f);
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 10; ++x) g.mark(x, y);
    EXPECT_EQ(g.layerCellPainted(0, 0), 1.f);
    EXPECT_EQ(g.markedCount(), 100u);
    g.mark(3, 3);  // marking twice counts once
    EXPECT_EQ(g.markedCount(), 100u);
    EXPECT_TRUE(g.markedAt({19.9f, 19.9f}));
    EXPECT_FALSE(g.markedAt({20.1f, 1.f}));
}

TEST(CoverageGrid, MarkSegmentMatchesBruteForce) {
    StrokeRng rng(42);
    for (int trial = 0; trial < 3000; ++trial) {
        CoverageGrid g(97, 73, 2.f, 10.f);
        glm::vec2 a{rng.uniform01() * 120.f - 10.f, rng.uniform01() * 90.f - 10.f};
        glm::vec2 b = trial % 7 == 0 ? a : glm::vec2(rng.uniform01() * 120.f - 10.f, rng.uniform01() * 90.f - 10.f);
        if (trial % 3 == 2) b = a + glm::vec2(rng.uniform01() - 0.5f, rng.uniform01() - 0.5f) * 16.f;  // a stroke's step
        if (trial % 5 == 0) b.y = a.y;  // horizontal
        if (trial % 5 == 1) b.x = a.x;  // vertical
        if (trial % 11 == 3) b = a + glm::vec2(1e-4f, 20.f);  // all but vertical
        float r = 0.5f + rng.uniform01() * 12.f;
        g.markSegment(a, b, r);
        // markSegment tests only the cells its rows' clipping leaves: the very marks the float test
        // of every cell gives (rim included), and the right ones away from the rim.
        const glm::vec2 ab = b - a;
        const float len2 = glm::dot(ab, ab), inv = len2 > 0.f ? 1.f / len2 : 0.f;
        for (int y = 0; y < g.height(); ++y)
            for (int x = 0; x < g.width(); ++x) {
                const glm::vec2 c = g.centre(x, y);
                const glm::vec2 off = c - (a + std::clamp(glm::dot(c - a, ab) * inv, 0.f, 1.f) * ab);
                ASSERT_EQ(g.marked(x, y), glm::dot(off, off) <= r * r) << trial << " cell " << x << "," << y;
                float d = distanceToSegment(c, a, b);
                if (std::abs(d - r) < 1e-3f) continue;  // on the rim: either answer is right
                ASSERT_EQ(g.marked(x, y), d <= r) << trial << " cell " << x << "," << y;
            }
    }
}

TEST(CoverageGrid, PaintedRadiusKeepsCellsInsideTheOpaqueCore) {
    for (float w : {3.f, 5.f, 10.f, 22.f, 40.f}) {
        float r = paintedRadius(w);
        EXPECT_LE(r, kPaintedCoreFraction * 0.5f * w);
        // The farthest pixel centre of a 2 px cell is 0.71 px from the cell centre.
        EXPECT_LE(r + 0.7072f, kOpaqueCoreFraction * 0.5f * w + 1e-4f) << w;
        EXPECT_GE(r, 0.f);
    }
}
