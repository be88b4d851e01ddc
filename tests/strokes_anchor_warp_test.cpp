// Barycentric anchor warping (Chen 2011 §3.2.3, eq. 7-12) and its fallbacks: exact for affine
// motion, accurate under a homography with real tracked matches, safe on degenerate input.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "support/known_motion.hpp"
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "strokes/anchor_warp.hpp"
#include "track/feature_tracker.hpp"

using namespace impasto;

namespace {

const std::string kData = "/usr/share/doc/opencv-doc/examples/data/";

glm::vec2 affine(glm::vec2 p) {
    return {1.02f * p.x - 0.03f * p.y + 5.5f, 0.015f * p.x + 0.99f * p.y - 3.25f};
}


glm::vec2 apply(const cv::Matx33d& h, glm::vec2 p) {
    const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1.0);
    return {float(q[0] / q[2]), float(q[1] / q[2])};
}

double percentile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, size_t(q * double(v.size())))];
}

bool finite(glm::vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

}  // namespace

TEST(StrokesAnchorWarp, BarycentricMatchesAHandComputedExample) {
    // P1 (1,1), P2 (5,2), P3 (2,6), P (3,3): det T = (1-2)(2-6) - (5-2)(1-6) = 19,
    // u = ((2-6)(3-2) + (2-5)(3-6)) / 19 = 5/19, v = ((6-1)(3-2) + (1-2)(3-6)) / 19 = 8/19, w = 6/19.
    const auto uvw = barycentric({3, 3}, {1, 1}, {5, 2}, {2, 6});
    ASSERT_TRUE(uvw.has_value());
    EXPECT_DOUBLE_EQ(uvw->x, 5.0 / 19.0);
    EXPECT_DOUBLE_EQ(uvw->y, 8.0 / 19.0);
    EXPECT_DOUBLE_EQ(uvw->z, 6.0 / 19.0);
    EXPECT_FALSE(barycentric({0, 0}, {0, 0}, {1, 1}, {2, 2}).has_value());

    // With the matches moved to P1' (11,0), P2' (15,4), P3' (10,9): P' = (235/19, 86/19).
    FeatureMatches m;
    m.previous = {{1, 1}, {5, 2}, {2, 6}};
    m.current = {{11, 0}, {15, 4}, {10, 9}};
    WarpStats stats;
    const auto out = warpAnchors({{3, 3}}, m, &stats);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_NEAR(out[0].x, 235.f / 19.f, 1e-5f);
    EXPECT_NEAR(out[0].y, 86.f / 19.f, 1e-5f);
    EXPECT_EQ(stats.warped, 1);
}

TEST(StrokesAnchorWarp, DegenerateTrianglesAreRecognised) {
    EXPECT_TRUE(nearlyDegenerate({0, 0}, {10, 0}, {20, 0}, 0.05));
    EXPECT_TRUE(nearlyDegenerate({0, 0}, {10, 0}, {20, 0.3}, 0.05));
    EXPECT_TRUE(nearlyDegenerate({4, 4}, {4, 4}, {4, 4}, 0.05));
    EXPECT_FALSE(nearlyDegenerate({0, 0}, {10, 0}, {5, 8.66}, 0.05));
    EXPECT_FALSE(nearlyDegenerate({0, 0}, {10, 0}, {3, 2}, 0.05));
}

TEST(StrokesAnchorWarp, ExactForAnAffineMotion) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> jitter(-4.f, 4.f);
    FeatureMatches m;
    for (int y = 0; y <= 480; y += 32)
        for (int x = 0; x <= 640; x += 32) {
            const glm::vec2 p(float(x) + jitter(rng), float(y) + jitter(rng));
            m.previous.push_back(p);
            m.current.push_back(affine(p));
        }
    std::vector<glm::vec2> anchors;
    for (int y = 10; y < 470; y += 7)
        for (int x = 10; x < 630; x += 7) anchors.emplace_back(float(x) + 0.3f, float(y) + 0.6f);
    WarpStats stats;
    const auto out = warpAnchors(anchors, m, &stats);
    ASSERT_EQ(out.size(), anchors.size());
    double worst = 0;
    for (size_t i = 0; i < anchors.size(); ++i) worst = std::max(worst, double(glm::length(out[i] - affine(anchors[i]))));
    EXPECT_LE(worst, 1e-3);
    EXPECT_EQ(stats.warped, int(anchors.size()));
}

TEST(StrokesAnchorWarp, FollowsAHomographyWithTrackedMatches) {
    for (const TrackerKind kind : {TrackerKind::Klt, TrackerKind::Sift}) {
        const cv::Mat bgr = cv::imread(kData + "graf1.png", cv::IMREAD_COLOR);
        if (bgr.empty()) GTEST_SKIP() << "opencv-doc is not installed";
        cv::Mat resized, a, b;
        cv::resize(bgr, resized, {1024, 768}, 0, 0, cv::INTER_AREA);
        cv::cvtColor(resized, a, cv::COLOR_BGR2GRAY);
        const cv::Matx33d h = impasto::testing::cameraStep(a.size());
        cv::warpPerspective(a, b, h, a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);

        TrackerParams tp;
        tp.kind = kind;
        FeatureTracker tracker(tp);
        tracker.track(a);
        const FeatureMatches m = tracker.track(b);
        ASSERT_GE(m.previous.size(), 100u);

        std::vector<glm::vec2> anchors;
        for (int y = 10; y < a.rows; y += 20)
            for (int x = 10; x < a.cols; x += 20) anchors.emplace_back(float(x), float(y));
        WarpStats stats, nearestStats;
        const auto out = warpAnchors(anchors, m, &stats);
        const auto byNearest = warpByNearestMatches(anchors, m, &nearestStats);
        std::vector<double> error, nearestError;
        for (size_t i = 0; i < anchors.size(); ++i) {
            error.push_back(glm::length(out[i] - apply(h, anchors[i])));
            nearestError.push_back(glm::length(byNearest[i] - apply(h, anchors[i])));
        }
        const double p50 = percentile(error, 0.5), p90 = percentile(error, 0.9);
        const double nearestP50 = percentile(nearestError, 0.5), nearestP90 = percentile(nearestError, 0.9);
        std::printf("[ warp   ] %s: %zu matches, %zu anchors, error median %.3f px, p90 %.3f px, max %.2f px "
                    "(nearest matches alone: %.3f, %.3f, %.2f); in the mesh %d, similarity %d\n",
                    kind == TrackerKind::Sift ? "sift" : "klt", m.previous.size(), anchors.size(), p50, p90,
                    percentile(error, 1.0), nearestP50, nearestP90, percentile(nearestError, 1.0), stats.inMesh,
                    stats.fallbackSimilarity);
        // Measured 0.094 / 0.30 (KLT) and 0.072 / 0.41 px (SIFT); the nearest-matches rule 0.104 / 0.42
        // and 0.086 / 0.55.
        EXPECT_LE(p50, 0.15);
        EXPECT_LE(p90, 0.6);
        EXPECT_LE(p90, nearestP90);
        EXPECT_EQ(stats.inMesh, int(anchors.size()));
        EXPECT_EQ(stats.warped + stats.fallbackSimilarity + stats.fallbackTranslation, int(anchors.size()));
    }
}

namespace {

// Matches on a jittered grid (no slivers), each moved by its own random few pixels.
FeatureMatches noisyGridMatches(uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> jitter(-12.f, 12.f), motion(-3.f, 3.f);
    FeatureMatches m;
    for (int y = 80; y <= 700; y += 62)
        for (int x = 90; x <= 940; x += 71) {
            const glm::vec2 p(float(x) + jitter(rng), float(y) + jitter(rng));
            m.previous.push_back(p);
            m.current.push_back(p + glm::vec2(motion(rng), motion(rng)));
        }
    return m;
}

}  // namespace

TEST(StrokesAnchorWarp, TheWarpIsContinuous) {
    // Matches that move every which way (worse than any tracker's noise): along lines across the
    // frame, inside the matches' hull and between it and the frame's sides, 0.01 px steps never
    // move more than 0.05 px (a stretch of 5; the triangles here stretch by at most ~1.3). The
    // nearest-matches rule jumps by pixels where the triangle it picks changes.
    const FeatureMatches m = noisyGridMatches(5);
    double worst = 0.0, worstNearest = 0.0;
    const std::array<std::array<glm::vec2, 2>, 4> lines{{{glm::vec2(0.f, 0.f), glm::vec2(1024.f, 768.f)},
                                                          {glm::vec2(0.f, 700.f), glm::vec2(1024.f, 20.f)},
                                                          {glm::vec2(3.f, 384.f), glm::vec2(1020.f, 390.f)},
                                                          {glm::vec2(512.f, 0.f), glm::vec2(530.f, 768.f)}}};
    for (const auto& [a, b] : lines) {
        const int steps = int(glm::length(b - a) / 0.01f);
        std::vector<glm::vec2> line;
        for (int i = 0; i <= steps; ++i) line.push_back(a + (b - a) * (float(i) / float(steps)));
        const auto moved = warpAnchors(line, m);
        const auto nearest = warpByNearestMatches(line, m);
        for (size_t i = 1; i < moved.size(); ++i) {
            worst = std::max(worst, double(glm::length(moved[i] - moved[i - 1])));
            worstNearest = std::max(worstNearest, double(glm::length(nearest[i] - nearest[i - 1])));
        }
    }
    std::printf("[ warp   ] largest move between points 0.01 px apart: %.4f px (nearest matches alone: %.2f px)\n",
                worst, worstNearest);
    EXPECT_LE(worst, 0.05);
    EXPECT_GE(worstNearest, 0.5);  // the test can tell a warp that tears
}

TEST(StrokesAnchorWarp, TheMeshTilesItsBoxAndCarriesTheMatches) {
    // The debug view's mesh is the one the warp uses: its triangles cover the box around the matches
    // and the anchors exactly once, every corner at a match goes where that match went, and a box
    // with its 32 ring vertices and n matches inside has 2n + 30 triangles (Euler).
    const FeatureMatches m = noisyGridMatches(5);
    std::vector<glm::vec2> anchors;
    for (int y = 0; y <= 768; y += 48)
        for (int x = 0; x <= 1024; x += 64) anchors.emplace_back(float(x), float(y));
    const std::vector<WarpTriangle> mesh = warpMesh(anchors, m);
    ASSERT_EQ(mesh.size(), 2 * m.previous.size() + 30);

    std::map<std::pair<float, float>, glm::vec2> wentTo;
    for (size_t i = 0; i < m.previous.size(); ++i) wentTo[{m.previous[i].x, m.previous[i].y}] = m.current[i];
    double area = 0.0;
    int ring = 0, atMatches = 0;
    for (const WarpTriangle& t : mesh) {
        const glm::dvec2 a(t.previous[0]), b(t.previous[1]), c(t.previous[2]);
        area += 0.5 * std::abs((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
        bool allMatches = true;
        for (size_t k = 0; k < 3; ++k) {
            const auto found = wentTo.find({t.previous[k].x, t.previous[k].y});
            if (found == wentTo.end()) {
                allMatches = false;
                continue;
            }
            EXPECT_EQ(t.current[k], found->second);
            ++atMatches;
        }
        EXPECT_EQ(t.ring, !allMatches);
        ring += t.ring;
    }
    // The box: a pixel beyond the anchors, which reach further than the matches here.
    EXPECT_NEAR(area, (1025.0 - -1.0) * (769.0 - -1.0), 1e-6 * area);
    EXPECT_GT(ring, 0);
    EXPECT_GT(atMatches, int(m.previous.size()));
    EXPECT_TRUE(warpMesh(anchors, FeatureMatches{{{1.f, 1.f}, {5.f, 1.f}}, {{2.f, 1.f}, {6.f, 1.f}}}).empty());
}

namespace {

// Whether d lies strictly inside the circle through a b c (any orientation), with a relative margin
// so that nearly cocircular points count as on it.
bool insideCircumcircle(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c, glm::dvec2 d) {
    const glm::dvec2 ad = a - d, bd = b - d, cd = c - d;
    const double det = glm::dot(ad, ad) * (bd.x * cd.y - cd.x * bd.y) + glm::dot(bd, bd) * (cd.x * ad.y - ad.x * cd.y) +
                       glm::dot(cd, cd) * (ad.x * bd.y - bd.x * ad.y);
    const double orientation = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    const double scale = glm::dot(ad, ad) * glm::dot(bd, bd) + glm::dot(cd, cd) * glm::dot(cd, cd) + 1.0;
    return det * (orientation > 0 ? 1.0 : -1.0) > 1e-9 * scale;
}

}  // namespace

TEST(StrokesAnchorWarp, InsideTheHullTheDelaunayTriangleHoldingTheAnchorMovesIt) {
    // The oracle, from the definition: the triangle of matches that holds the anchor and whose
    // circumcircle holds no other match. Where that circle lies within the matches' bounding box
    // (so that no vertex of the mesh's ring can be inside it either), the warp must be eq. 7-12 in
    // that triangle, to the bit (its corners in ascending order, as the mesh takes them).
    std::mt19937 rng(2011);
    std::uniform_real_distribution<float> x(0.f, 1024.f), y(0.f, 768.f);
    FeatureMatches m;
    for (int i = 0; i < 60; ++i) {
        const glm::vec2 p(x(rng), y(rng));
        m.previous.push_back(p);
        m.current.push_back(p + glm::vec2(0.01f * p.y - 2.f, 3.f - 0.02f * p.x) + glm::vec2(x(rng), y(rng)) * 0.004f);
    }
    glm::dvec2 lo(1e9), hi(-1e9);
    for (const glm::vec2& p : m.previous) {
        lo = glm::min(lo, glm::dvec2(p));
        hi = glm::max(hi, glm::dvec2(p));
    }
    std::vector<glm::vec2> anchors;
    for (int i = 0; i < 3000; ++i) anchors.emplace_back(x(rng), y(rng));
    WarpStats stats;
    const auto out = warpAnchors(anchors, m, &stats);
    const auto prev = [&](int i) { return glm::dvec2(m.previous[size_t(i)]); };
    const auto cur = [&](int i) { return glm::dvec2(m.current[size_t(i)]); };
    const int n = int(m.previous.size());
    int checked = 0;
    for (size_t q = 0; q < anchors.size(); ++q) {
        const glm::dvec2 p(anchors[q]);
        int found = 0;
        for (int a = 0; a < n && !found; ++a)
            for (int b = a + 1; b < n && !found; ++b)
                for (int c = b + 1; c < n && !found; ++c) {
                    const auto uvw = barycentric(p, prev(a), prev(b), prev(c));
                    if (!uvw || std::min({uvw->x, uvw->y, uvw->z}) < 1e-6) continue;
                    bool empty = true;
                    for (int d = 0; d < n && empty; ++d)
                        if (d != a && d != b && d != c) empty = !insideCircumcircle(prev(a), prev(b), prev(c), prev(d));
                    if (!empty) continue;
                    found = 1;
                    // The circumcircle within the matches' box: the ring cannot reach into it.
                    const glm::dvec2 ab = prev(b) - prev(a), ac = prev(c) - prev(a);
                    const double d2 = 2.0 * (ab.x * ac.y - ab.y * ac.x);
                    const glm::dvec2 centre = prev(a) + glm::dvec2(ac.y * glm::dot(ab, ab) - ab.y * glm::dot(ac, ac),
                                                                   ab.x * glm::dot(ac, ac) - ac.x * glm::dot(ab, ab)) / d2;
                    const double r = glm::length(prev(a) - centre);
                    if (centre.x - r < lo.x || centre.y - r < lo.y || centre.x + r > hi.x || centre.y + r > hi.y) continue;
                    if (nearlyDegenerate(prev(a), prev(b), prev(c), 0.05)) continue;
                    const glm::vec2 want(uvw->x * cur(a) + uvw->y * cur(b) + uvw->z * cur(c));
                    EXPECT_TRUE(std::memcmp(&want, &out[q], sizeof want) == 0)
                        << anchors[q].x << "," << anchors[q].y << ": " << out[q].x << "," << out[q].y << " vs "
                        << want.x << "," << want.y;
                    ++checked;
                }
    }
    std::printf("[ warp   ] %d of %zu anchors checked against the oracle\n", checked, anchors.size());
    EXPECT_GE(checked, 1000);
    EXPECT_EQ(stats.inMesh, int(anchors.size()));
}

TEST(StrokesAnchorWarp, CollinearFeaturesStillFollowARigidMotion) {
    // Every match on one line: no triangle of matches exists. The nearest-matches rule fits a
    // similarity, which follows a rigid motion exactly; the mesh's triangles join the line to its
    // ring, which that rule moves, so they do too.
    const float c = std::cos(0.02f), s = std::sin(0.02f);
    const auto rigid = [&](glm::vec2 p) { return glm::vec2(c * p.x - s * p.y + 4.f, s * p.x + c * p.y - 2.f); };
    FeatureMatches m;
    for (int x = 0; x <= 600; x += 15) {
        m.previous.emplace_back(float(x), 200.f);
        m.current.push_back(rigid(m.previous.back()));
    }
    std::vector<glm::vec2> anchors;
    for (int y = 0; y <= 400; y += 40)
        for (int x = -40; x <= 640; x += 40) anchors.emplace_back(float(x), float(y));
    WarpStats nearest, stats;
    const auto byNearest = warpByNearestMatches(anchors, m, &nearest);
    const auto out = warpAnchors(anchors, m, &stats);
    for (size_t i = 0; i < anchors.size(); ++i) {
        ASSERT_TRUE(finite(out[i]));
        EXPECT_LE(glm::length(byNearest[i] - rigid(anchors[i])), 1e-2f) << anchors[i].x << "," << anchors[i].y;
        EXPECT_LE(glm::length(out[i] - rigid(anchors[i])), 1e-2f) << anchors[i].x << "," << anchors[i].y;
    }
    EXPECT_EQ(nearest.warped, 0);
    EXPECT_EQ(nearest.fallbackSimilarity, int(anchors.size()));
    EXPECT_EQ(stats.inMesh, int(anchors.size()));
}

TEST(StrokesAnchorWarp, AnchorsFarOutsideEveryTriangleUseTheSimilarityFallback) {
    FeatureMatches m;
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 5; ++x) {
            m.previous.emplace_back(300.f + 10.f * float(x) + 0.5f * float(y), 300.f + 10.f * float(y));
            m.current.push_back(m.previous.back() + glm::vec2(2.f, 1.f));
        }
    WarpStats stats;
    const auto out = warpAnchors({{0.f, 0.f}, {900.f, 700.f}, {320.f, 320.f}}, m, &stats);
    EXPECT_EQ(stats.fallbackSimilarity, 2);
    EXPECT_EQ(stats.warped, 1);
    EXPECT_NEAR(out[0].x, 2.f, 1e-3f);
    EXPECT_NEAR(out[1].y, 701.f, 1e-3f);
}

TEST(StrokesAnchorWarp, FewMatchesTranslateOrKeep) {
    const std::vector<glm::vec2> anchors{{10, 10}, {300, 200}};
    WarpStats stats;
    EXPECT_EQ(warpAnchors(anchors, FeatureMatches{}, &stats), anchors);
    EXPECT_EQ(stats.kept, 2);

    FeatureMatches one;
    one.previous = {{50, 50}};
    one.current = {{53, 46}};
    stats = {};
    auto out = warpAnchors(anchors, one, &stats);
    EXPECT_EQ(out[0], glm::vec2(13, 6));
    EXPECT_EQ(out[1], glm::vec2(303, 196));
    EXPECT_EQ(stats.fallbackTranslation, 2);

    FeatureMatches two = one;
    two.previous.push_back({100, 100});
    two.current.push_back({101, 102});  // displacements (3,-4) and (1,2): median (2,-1)
    stats = {};
    out = warpAnchors(anchors, two, &stats);
    EXPECT_EQ(out[0], glm::vec2(12, 9));
    EXPECT_EQ(stats.fallbackTranslation, 2);

    FeatureMatches broken = one;
    broken.current.clear();
    EXPECT_THROW(warpAnchors(anchors, broken), Error);
}

namespace {

// The nearest-matches rule as first written: k nearest by growing rings of a grid, then every triple
// of them tried (Chen 2011 §3.2.3 with the fallbacks). warpByNearestMatches finds its answers with
// far less work and must give the very same floats, so this is kept here as the reference.
class ReferenceGrid {
public:
    explicit ReferenceGrid(const std::vector<glm::vec2>& points) : points_(points) {
        glm::vec2 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
        for (const glm::vec2& p : points) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        origin_ = lo;
        const glm::vec2 extent = glm::max(hi - lo, glm::vec2(1.f));
        cell_ = std::max(1.f, std::sqrt(extent.x * extent.y * 2.f / float(points.size())));
        width_ = int(extent.x / cell_) + 1;
        height_ = int(extent.y / cell_) + 1;
        cells_.resize(size_t(width_) * size_t(height_));
        for (size_t i = 0; i < points.size(); ++i)
            cells_[size_t(cellY(points[i].y) * width_ + cellX(points[i].x))].push_back(int(i));
    }

    int nearest(glm::vec2 q, int k, std::vector<int>& out) const {
        std::vector<float> dist(static_cast<size_t>(k));
        out.assign(size_t(k), -1);
        int found = 0;
        const int qx = int(std::floor((q.x - origin_.x) / cell_)), qy = int(std::floor((q.y - origin_.y) / cell_));
        const int dx = qx < 0 ? -qx : (qx >= width_ ? qx - width_ + 1 : 0);
        const int dy = qy < 0 ? -qy : (qy >= height_ ? qy - height_ + 1 : 0);
        const int lastRing = std::max({std::abs(qx), std::abs(qx - width_ + 1), std::abs(qy), std::abs(qy - height_ + 1)});
        for (int r = std::max(dx, dy); r <= lastRing; ++r) {
            const float reach = float(r - 1) * cell_;
            if (found == k && dist[size_t(k - 1)] <= reach * reach && r > 0) break;
            for (int y = qy - r; y <= qy + r; ++y) {
                if (y < 0 || y >= height_) continue;
                const bool edgeRow = y == qy - r || y == qy + r;
                for (int x = qx - r; x <= qx + r; x += (edgeRow || r == 0) ? 1 : 2 * r) {
                    if (x < 0 || x >= width_) continue;
                    for (int i : cells_[size_t(y * width_ + x)]) {
                        const glm::vec2 d = points_[size_t(i)] - q;
                        const float dd = d.x * d.x + d.y * d.y;
                        if (found == k && dd >= dist[size_t(k - 1)]) continue;
                        int pos = found < k ? found++ : k - 1;
                        while (pos > 0 && dist[size_t(pos - 1)] > dd) {
                            dist[size_t(pos)] = dist[size_t(pos - 1)];
                            out[size_t(pos)] = out[size_t(pos - 1)];
                            --pos;
                        }
                        dist[size_t(pos)] = dd;
                        out[size_t(pos)] = i;
                    }
                }
            }
        }
        return found;
    }

private:
    int cellX(float x) const { return std::clamp(int((x - origin_.x) / cell_), 0, width_ - 1); }
    int cellY(float y) const { return std::clamp(int((y - origin_.y) / cell_), 0, height_ - 1); }
    const std::vector<glm::vec2>& points_;
    glm::vec2 origin_{0.f};
    float cell_ = 1.f;
    int width_ = 1, height_ = 1;
    std::vector<std::vector<int>> cells_;
};

double referenceMedian(std::vector<double> v) {
    const size_t n = v.size(), mid = n / 2;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(mid), v.end());
    if (n % 2) return v[mid];
    const double upper = v[mid];
    return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + std::ptrdiff_t(mid)));
}

std::vector<glm::vec2> referenceWarp(const std::vector<glm::vec2>& anchors, const FeatureMatches& m, WarpStats& s,
                                     const WarpParams& params = {}) {
    const int matches = int(m.previous.size());
    const ReferenceGrid grid(m.previous);
    const int k = std::min(params.neighbours, matches);
    std::vector<int> nb;
    std::vector<glm::vec2> out;
    struct Tri {
        int a = -1, b = -1, c = -1;
        glm::dvec3 uvw{0.0};
        double lowest = -std::numeric_limits<double>::infinity();
    };
    for (const glm::vec2& anchor : anchors) {
        const glm::dvec2 p(anchor);
        const int found = grid.nearest(anchor, k, nb);
        const auto prev = [&](int q) { return glm::dvec2(m.previous[size_t(nb[size_t(q)])]); };
        const auto cur = [&](int q) { return glm::dvec2(m.current[size_t(nb[size_t(q)])]); };
        const auto tryTriangle = [&](int a, int b, int c) {
            Tri t;
            if (nearlyDegenerate(prev(a), prev(b), prev(c), params.degenerateAreaFraction)) return t;
            const auto uvw = barycentric(p, prev(a), prev(b), prev(c));
            if (!uvw) return t;
            return Tri{a, b, c, *uvw, std::min({uvw->x, uvw->y, uvw->z})};
        };
        Tri best = tryTriangle(0, 1, 2);
        if (best.a < 0 || best.lowest < 0.0) {
            Tri outside = best, inside;
            int insideRank = std::numeric_limits<int>::max();
            for (int a = 0; a < found; ++a)
                for (int b = a + 1; b < found; ++b)
                    for (int c = b + 1; c < found; ++c) {
                        const Tri t = tryTriangle(a, b, c);
                        if (t.a < 0) continue;
                        if (t.lowest >= 0.0 && a + b + c < insideRank) {
                            inside = t;
                            insideRank = a + b + c;
                        } else if (t.lowest > outside.lowest) {
                            outside = t;
                        }
                    }
            best = inside.a >= 0 ? inside : outside;
        }
        if (best.a >= 0 && best.lowest >= double(params.minBarycentric)) {
            out.push_back(glm::vec2(best.uvw.x * cur(best.a) + best.uvw.y * cur(best.b) + best.uvw.z * cur(best.c)));
            ++s.warped;
            continue;
        }
        glm::dvec2 c0(0.0), c1(0.0);
        for (int q = 0; q < found; ++q) {
            c0 += prev(q);
            c1 += cur(q);
        }
        c0 /= double(found);
        c1 /= double(found);
        double re = 0.0, im = 0.0, norm = 0.0;
        for (int q = 0; q < found; ++q) {
            const glm::dvec2 z = prev(q) - c0, w = cur(q) - c1;
            re += z.x * w.x + z.y * w.y;
            im += z.x * w.y - z.y * w.x;
            norm += z.x * z.x + z.y * z.y;
        }
        if (norm >= 1e-9) {
            re /= norm;
            im /= norm;
            const glm::dvec2 d = p - c0;
            out.push_back(glm::vec2(c1 + glm::dvec2(re * d.x - im * d.y, im * d.x + re * d.y)));
            ++s.fallbackSimilarity;
            continue;
        }
        std::vector<double> xs, ys;
        for (int q = 0; q < found; ++q) {
            xs.push_back(cur(q).x - prev(q).x);
            ys.push_back(cur(q).y - prev(q).y);
        }
        out.push_back(glm::vec2(p + glm::dvec2(referenceMedian(xs), referenceMedian(ys))));
        ++s.fallbackTranslation;
    }
    return out;
}

bool sameBits(glm::vec2 a, glm::vec2 b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST(StrokesAnchorWarp, NearestMatchesGiveTheSameFloatsAsTryingEveryTriangle) {
    // Matches spread like tracked corners, clustered, on an integer lattice (exact distance ties),
    // with duplicates and collinear runs; anchors everywhere, many of them (the fast lookup and the
    // threads), consecutive repeats (a stroke's anchor and first control point), inside and outside.
    std::mt19937 rng(2011);
    std::uniform_real_distribution<float> unit(0.f, 1.f);
    for (int round = 0; round < 12; ++round) {
        FeatureMatches m;
        const int n = 3 + int(rng() % 140);
        for (int i = 0; i < n; ++i) {
            glm::vec2 p;
            switch (round % 4) {
                case 0: p = {unit(rng) * 1024.f, unit(rng) * 768.f}; break;
                case 1: p = {400.f + unit(rng) * 200.f, 300.f + unit(rng) * 150.f}; break;
                case 2: p = {float(rng() % 12) * 64.f, float(rng() % 9) * 64.f}; break;
                default: p = i % 3 ? glm::vec2(float(i) * 7.f, 100.f + float(i % 5)) : glm::vec2(unit(rng) * 900.f, unit(rng) * 700.f);
            }
            m.previous.push_back(p);
            m.current.push_back(p + glm::vec2(3.f * unit(rng) - 1.f, 2.f * unit(rng) - 1.f) + 0.01f * p);
        }
        if (n > 10) {
            m.previous[5] = m.previous[4];  // a duplicate feature
            m.current[5] = m.current[4] + glm::vec2(0.5f);
        }
        std::vector<glm::vec2> anchors;
        const int count = round % 3 == 0 ? 500 : 12000;
        for (int i = 0; i < count; ++i) {
            glm::vec2 a = round % 4 == 2 && i % 2 ? glm::vec2(float(rng() % 33) * 32.f, float(rng() % 25) * 32.f)
                                                  : glm::vec2(unit(rng) * 1200.f - 80.f, unit(rng) * 900.f - 60.f);
            anchors.push_back(a);
            if (i % 5 == 0) anchors.push_back(a);
        }
        WarpParams params;
        params.neighbours = round % 5 == 4 ? 5 : round % 5 == 3 ? 12 : 8;
        WarpStats fast, slow;
        const auto got = warpByNearestMatches(anchors, m, &fast, params);
        const auto want = referenceWarp(anchors, m, slow, params);
        ASSERT_EQ(got.size(), want.size());
        int differ = 0;
        for (size_t i = 0; i < got.size(); ++i)
            if (!sameBits(got[i], want[i]) && differ++ < 3)
                ADD_FAILURE() << "round " << round << " anchor " << anchors[i].x << "," << anchors[i].y << ": "
                              << got[i].x << "," << got[i].y << " vs " << want[i].x << "," << want[i].y;
        EXPECT_EQ(differ, 0) << "round " << round;
        EXPECT_EQ(fast.warped, slow.warped);
        EXPECT_EQ(fast.fallbackSimilarity, slow.fallbackSimilarity);
        EXPECT_EQ(fast.fallbackTranslation, slow.fallbackTranslation);
    }
}
