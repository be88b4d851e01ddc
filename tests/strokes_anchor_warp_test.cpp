// Barycentric anchor warping (Chen 2011 §3.2.3, eq. 7-12) and its fallbacks: exact for affine
// motion, accurate under a homography with real tracked matches, safe on degenerate input.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "support/known_motion.hpp"
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "impasto/error.hpp"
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
        WarpStats stats;
        const auto t0 = std::chrono::steady_clock::now();
        const auto out = warpAnchors(anchors, m, &stats);
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        std::vector<double> error;
        for (size_t i = 0; i < anchors.size(); ++i) error.push_back(glm::length(out[i] - apply(h, anchors[i])));
        const double p50 = percentile(error, 0.5), p90 = percentile(error, 0.9);
        std::printf("[ warp   ] %s: %zu matches, %zu anchors in %.2f ms, error median %.3f px, p90 %.3f px, "
                    "max %.2f px; warped %d, similarity %d, translation %d\n",
                    kind == TrackerKind::Sift ? "sift" : "klt", m.previous.size(), anchors.size(), ms, p50, p90,
                    percentile(error, 1.0), stats.warped, stats.fallbackSimilarity, stats.fallbackTranslation);
        EXPECT_LE(p50, 0.5);
        EXPECT_LE(p90, 2.0);
        EXPECT_EQ(stats.warped + stats.fallbackSimilarity + stats.fallbackTranslation, int(anchors.size()));
    }
}

TEST(StrokesAnchorWarp, CollinearFeaturesUseTheSimilarityFallback) {
    // Every match on one line: no triangle exists; a similarity still follows a rigid motion exactly.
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
    WarpStats stats;
    const auto out = warpAnchors(anchors, m, &stats);
    for (size_t i = 0; i < anchors.size(); ++i) {
        ASSERT_TRUE(finite(out[i]));
        EXPECT_LE(glm::length(out[i] - rigid(anchors[i])), 1e-2f) << anchors[i].x << "," << anchors[i].y;
    }
    EXPECT_EQ(stats.warped, 0);
    EXPECT_EQ(stats.fallbackSimilarity, int(anchors.size()));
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
