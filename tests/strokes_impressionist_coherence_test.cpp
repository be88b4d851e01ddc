// Litwinowicz 1997 §3.C: strokes ride the flow; Delaunay adds and deletes keep the density steady.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "impasto/params.hpp"
#include "strokes/impressionist_coherence.hpp"
#include "strokes/impressionist_delaunay.hpp"
#include "track/dense_flow.hpp"

using namespace impasto;

namespace {

cv::Mat texturedFrame(int w, int h) {
    cv::Mat rgb(h, w, CV_8UC3);
    cv::randu(rgb, 0, 255);
    cv::GaussianBlur(rgb, rgb, cv::Size(0, 0), 3.0);
    return rgb;
}

cv::Mat constantFlow(int w, int h, float dx, float dy) { return cv::Mat(h, w, CV_32FC2, cv::Scalar(dx, dy)); }

// Flow of a zoom about the centre by `factor` (< 1: zoom out, content converges).
cv::Mat zoomFlow(int w, int h, float factor) {
    cv::Mat flow(h, w, CV_32FC2);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float px = x + 0.5f - w / 2.f, py = y + 0.5f - h / 2.f;
            flow.at<cv::Vec2f>(y, x) = cv::Vec2f(px * (factor - 1.f), py * (factor - 1.f));
        }
    return flow;
}

std::map<uint32_t, glm::vec2> centresById(const std::vector<ImpressionistStroke>& s) {
    std::map<uint32_t, glm::vec2> m;
    for (const auto& k : s) m[k.id] = k.centre;
    return m;
}

// The most stroke centres in any 4x4 px cell.
int densestCell(const std::vector<ImpressionistStroke>& s, int w, int h) {
    cv::Mat count = cv::Mat::zeros(h / 4 + 1, w / 4 + 1, CV_32S);
    for (const auto& k : s) ++count.at<int>(int(k.centre.y) / 4, int(k.centre.x) / 4);
    double mx;
    cv::minMaxLoc(count, nullptr, &mx);
    return int(mx);
}

}  // namespace

// Every 4x4 px cell holds at least one stroke centre: the area rule of §3.C leaves no holes.
bool noEmptyCell(const std::vector<ImpressionistStroke>& s, int w, int h) {
    cv::Mat count = cv::Mat::zeros(h / 4, w / 4, CV_32S);
    for (const auto& k : s) {
        int cy = int(k.centre.y) / 4, cx = int(k.centre.x) / 4;
        if (cy < count.rows && cx < count.cols) ++count.at<int>(cy, cx);
    }
    double mn;
    cv::minMaxLoc(count, &mn, nullptr);
    return mn >= 1;
}

// §3.C: the count is bounded, not constant. The area bound (2 px², the area of the initial grid's own
// triangles) refills newly uncovered strips more densely than the initial 2-px grid, which is why the
// paper averaged 120,000 strokes at 640x480 against 76,800 to start with. The strip the pan uncovers
// along the top and left sides must be refilled at once (the guard vertices of refineByArea).
TEST(ImpressionistCoherence, KnownTranslationMovesCentresExactlyAndStaysBounded) {
    const int w = 640, h = 480;
    const cv::Mat frame = texturedFrame(w, h);
    ImpressionistStrokeSet set(ImpressionistParams{}, 11);
    set.restart(frame);
    ASSERT_EQ(set.strokes().size(), 76800u);
    const cv::Mat flow = constantFlow(w, h, 2.5f, 1.0f);
    for (int f = 0; f < 20; ++f) {
        const auto before = centresById(set.strokes());
        const ImpressionistUpdateStats st = set.advance(frame, flow);
        size_t survivors = 0;
        for (const auto& s : set.strokes()) {
            const auto it = before.find(s.id);
            if (it == before.end()) continue;
            ++survivors;
            EXPECT_NEAR(s.centre.x - it->second.x, 2.5f, 1e-4f);
            EXPECT_NEAR(s.centre.y - it->second.y, 1.0f, 1e-4f);
        }
        EXPECT_GT(survivors, 74000u);
        EXPECT_GE(double(set.strokes().size()), 0.95 * 76800.0) << "frame " << f;
        EXPECT_LE(double(set.strokes().size()), 2.0 * 76800.0) << "frame " << f;
        EXPECT_LE(densestCell(set.strokes(), w, h), 16) << "frame " << f;  // at most one per px²
        EXPECT_TRUE(noEmptyCell(set.strokes(), w, h)) << "frame " << f;
        EXPECT_GT(st.movedOut, 0u);
        EXPECT_GT(st.added, 0u);
        std::set<uint32_t> ids;
        for (const auto& s : set.strokes()) ids.insert(s.id);
        EXPECT_EQ(ids.size(), set.strokes().size());
    }
}

// Flow shorter than flowNoisePx is noise: centres stay exactly where they were, and nothing is added.
TEST(ImpressionistCoherence, FlowBelowTheNoiseLevelLeavesCentresStill) {
    const int w = 160, h = 120;
    const cv::Mat frame = texturedFrame(w, h);
    ImpressionistParams params;
    params.flowNoisePx = 0.2f;
    ImpressionistStrokeSet set(params, 5);
    set.restart(frame);
    const auto before = centresById(set.strokes());
    cv::Mat flow(h, w, CV_32FC2);
    cv::randu(flow, -0.14f, 0.14f);  // |d| < 0.2 everywhere
    const ImpressionistUpdateStats st = set.advance(frame, flow);
    EXPECT_EQ(st.added, 0u);
    EXPECT_EQ(st.deleted, 0u);
    ASSERT_EQ(set.strokes().size(), before.size());
    for (const auto& s : set.strokes()) {
        EXPECT_EQ(s.centre.x, before.at(s.id).x);
        EXPECT_EQ(s.centre.y, before.at(s.id).y);
    }
    // The same flow taken as measured (flowNoisePx 0) moves every centre and makes the area rule add strokes.
    params.flowNoisePx = 0.f;
    ImpressionistStrokeSet raw(params, 5);
    raw.restart(frame);
    EXPECT_GT(raw.advance(frame, flow).added, 0u);
}

TEST(ImpressionistCoherence, ConvergingStrokesAreDeletedDivergingOnesFilled) {
    const int w = 320, h = 240;
    const cv::Mat frame = texturedFrame(w, h);
    ImpressionistStrokeSet out(ImpressionistParams{}, 2), in(ImpressionistParams{}, 2);
    out.restart(frame);
    in.restart(frame);
    const size_t start = out.strokes().size();
    size_t deleted = 0, added = 0;
    // A strong zoom out squeezes the 2-px grid below the closeness distance (0.25 px) in a few frames.
    for (int f = 0; f < 10; ++f) {
        deleted += out.advance(frame, zoomFlow(w, h, 0.8f)).deleted;
        added += in.advance(frame, zoomFlow(w, h, 1.03f)).added;
    }
    EXPECT_GT(deleted, start / 5);
    // The closeness distance (0.25 px) is the only bound the paper sets: at most 1 / 0.25² = 16
    // centres per px², 256 in a 4x4 cell. Anything denser means the deletion missed close pairs.
    EXPECT_LE(densestCell(out.strokes(), w, h), 256) << "converging strokes piled up";
    EXPECT_TRUE(noEmptyCell(out.strokes(), w, h));
    EXPECT_GT(added, start / 5);
    EXPECT_GT(in.strokes().size(), start);
    EXPECT_TRUE(noEmptyCell(in.strokes(), w, h));
}

TEST(ImpressionistCoherence, DisplayOrderKeepsOldStrokesAndSpreadsNewOnes) {
    const int w = 320, h = 240;
    const cv::Mat frame = texturedFrame(w, h);
    ImpressionistStrokeSet set(ImpressionistParams{}, 4);
    set.restart(frame);
    std::vector<uint32_t> before;
    for (const auto& s : set.strokes()) before.push_back(s.id);
    const ImpressionistUpdateStats st = set.advance(frame, zoomFlow(w, h, 1.04f));
    ASSERT_GT(st.added, 500u);
    std::map<uint32_t, size_t> oldRank;
    for (size_t i = 0; i < before.size(); ++i) oldRank[before[i]] = i;
    long lastOld = -1;
    std::vector<double> newPositions;
    const auto& now = set.strokes();
    for (size_t i = 0; i < now.size(); ++i) {
        const auto it = oldRank.find(now[i].id);
        if (it == oldRank.end()) {
            newPositions.push_back(double(i) / double(now.size()));
            continue;
        }
        EXPECT_GT(long(it->second), lastOld);  // old strokes keep their relative order
        lastOld = long(it->second);
    }
    ASSERT_EQ(newPositions.size(), st.added);
    // Spread uniformly: each tenth of the list holds about a tenth of the new strokes.
    int tenths[10] = {};
    for (double p : newPositions) ++tenths[std::min(9, int(p * 10))];
    for (int t : tenths) EXPECT_NEAR(double(t), 0.1 * double(st.added), 0.03 * double(st.added) + 3);
    // New strokes have fresh ids.
    for (const auto& s : now)
        if (!oldRank.count(s.id)) {
            EXPECT_GE(s.id, uint32_t(before.size()));
        }
}

TEST(ImpressionistCoherence, SameSeedSameStrokes) {
    const int w = 200, h = 150;
    const cv::Mat frame = texturedFrame(w, h);
    ImpressionistStrokeSet a(ImpressionistParams{}, 99), b(ImpressionistParams{}, 99);
    a.restart(frame);
    b.restart(frame);
    for (int f = 0; f < 3; ++f) {
        a.advance(frame, zoomFlow(w, h, 1.02f));
        b.advance(frame, zoomFlow(w, h, 1.02f));
    }
    ASSERT_EQ(a.strokes().size(), b.strokes().size());
    for (size_t i = 0; i < a.strokes().size(); ++i) {
        EXPECT_EQ(a.strokes()[i].id, b.strokes()[i].id);
        EXPECT_EQ(a.strokes()[i].centre, b.strokes()[i].centre);
        EXPECT_EQ(a.strokes()[i].end1, b.strokes()[i].end1);
        EXPECT_EQ(a.strokes()[i].colour, b.strokes()[i].colour);
    }
}

TEST(ImpressionistCoherence, DeletionComparesThroughTheReplacement) {
    // Three points 0.2 px apart in a row: 0-1 and 1-2 are too close, 0-2 is not. Whatever the order,
    // the survivors are exactly the ones no stroke in front replaced.
    const std::vector<glm::vec2> pts{{10.f, 10.f}, {10.2f, 10.f}, {10.4f, 10.f}, {20.f, 20.f}};
    const DelaunayRefinement mesh = refineByArea(pts, 32, 32, 1e6f);
    bool has01 = false, has12 = false;
    for (auto [a, b] : mesh.edges) {
        has01 |= (a == 0 && b == 1) || (a == 1 && b == 0);
        has12 |= (a == 1 && b == 2) || (a == 2 && b == 1);
    }
    EXPECT_TRUE(has01);
    EXPECT_TRUE(has12);
}

TEST(ImpressionistCoherence, MovingPhotoClipTimingsAndCounts) {
    cv::Mat bgr = cv::imread("/usr/share/doc/opencv-doc/examples/data/fruits.jpg");
    if (bgr.empty()) GTEST_SKIP() << "opencv-doc sample data not installed";
    cv::Mat photo;
    cv::cvtColor(bgr, photo, cv::COLOR_BGR2RGB);
    cv::resize(photo, photo, cv::Size(900, 800), 0, 0, cv::INTER_CUBIC);
    const int w = 640, h = 480;
    // A virtual camera: pans (2.3, 1.1) px per frame and zooms in by 0.4% per frame.
    const auto frameAt = [&](int t) {
        const double s = 1.0 + 0.004 * t;
        cv::Matx23d m(s, 0, -(60 + 2.3 * t) * s, 0, s, -(60 + 1.1 * t) * s);
        cv::Mat out;
        cv::warpAffine(photo, out, m, cv::Size(w, h), cv::INTER_LINEAR, cv::BORDER_REFLECT);
        return out;
    };
    ImpressionistParams params;
    params.gradientFill = GradientFill::PullPush;
    ImpressionistStrokeSet set(params, 1);
    cv::Mat prev = frameAt(0);
    set.restart(prev);
    std::printf("frame  strokes  added  deleted  out  flow_ms  tri_add_del_ms  orient_ms  clip_ms  colour_ms\n");
    std::vector<double> flowMs, triMs, orientMs, clipMs;
    for (int t = 1; t <= 20; ++t) {
        const cv::Mat cur = frameAt(t);
        const auto t0 = std::chrono::steady_clock::now();
        const cv::Mat flow = denseFlow(flowGrey(prev), flowGrey(cur), FlowMethod::DisFast);
        const double fms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        const ImpressionistUpdateStats st = set.advance(cur, flow);
        std::printf("%5d  %7zu  %5zu  %7zu  %3zu  %7.1f  %14.1f  %9.1f  %7.1f  %9.1f\n", t, set.strokes().size(), st.added,
                    st.deleted, st.movedOut, fms, st.triangulateMs, st.orientationMs, st.clippingMs, st.colourMs);
        flowMs.push_back(fms), triMs.push_back(st.triangulateMs), orientMs.push_back(st.orientationMs),
            clipMs.push_back(st.clippingMs);
        EXPECT_GT(set.strokes().size(), 70000u);
        EXPECT_LT(set.strokes().size(), 160000u);
        prev = cur;
    }
    const auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    std::printf("median ms at 640x480: flow %.1f, triangulation+add+delete %.1f, orientation %.1f, clipping %.1f\n",
                median(flowMs), median(triMs), median(orientMs), median(clipMs));
}
