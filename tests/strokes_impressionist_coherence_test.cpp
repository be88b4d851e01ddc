// Litwinowicz 1997 §3.C: strokes ride the flow; Delaunay adds and deletes keep the density steady.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "base/params.hpp"
#include "strokes/impressionist_coherence.hpp"
#include "strokes/impressionist_delaunay.hpp"
#include "strokes/parallel_tasks.hpp"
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

// Random steps of up to 0.4 px, on a zoom out about the left half's centre (closeness deletions) and a
// zoom in about the right half's (new strokes); flow is CV_32FC2.
void convergingAndDivergingFlow(cv::RNG& rng, cv::Mat& flow) {
    const int w = flow.cols, h = flow.rows;
    rng.fill(flow, cv::RNG::UNIFORM, cv::Scalar(-0.4, -0.4), cv::Scalar(0.4, 0.4));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float zoom = x < w / 2 ? -0.08f : 0.05f, cx = x < w / 2 ? w / 4.f : 3.f * w / 4.f;
            cv::Vec2f& d = flow.at<cv::Vec2f>(y, x);
            d[0] += zoom * (float(x) + 0.5f - cx);
            d[1] += zoom * (float(y) + 0.5f - h / 2.f);
        }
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
    // The same flow taken as measured (flowNoisePx 0) moves every centre and makes the paper's area rule add
    // strokes (the grid's own triangles sit exactly at its bound; the default gap bound has some slack).
    params.flowNoisePx = 0.f;
    params.coverRadiusPx = 0.f;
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

// The strokes a frame takes out (for their fade-out): every one the new list lacks, each as the last
// frame had it (its centre from before the move) and after the nearest stroke before it in the last
// order that stays; both ways out: pushed out of the frame by a pan, deleted by a zoom out.
TEST(ImpressionistCoherence, ReportsTheStrokesItTakesOutAsTheyWere) {
    const int w = 320, h = 240;
    const cv::Mat frame = texturedFrame(w, h);
    for (const cv::Mat& flow : {constantFlow(w, h, 7.5f, -3.f), zoomFlow(w, h, 0.8f)}) {
        ImpressionistStrokeSet set(ImpressionistParams{}, 3);
        set.restart(frame);
        set.advance(frame, zoomFlow(w, h, 0.9f));
        const std::vector<ImpressionistStroke> last = set.strokes();
        std::vector<RemovedStroke> removed;
        const ImpressionistUpdateStats st = set.moveAddDelete(flow, ImpressionistStrokeSet::kNoMotion, &removed);
        ASSERT_GT(removed.size(), 100u);
        // The deleted count also holds new strokes deleted at once, which never existed for the caller.
        EXPECT_GE(removed.size(), st.movedOut);
        EXPECT_LE(removed.size(), st.movedOut + st.deleted);
        std::set<uint32_t> now;
        for (const ImpressionistStroke& s : set.strokes()) now.insert(s.id);
        // The expected list: the last order's strokes the new one lacks, each after the last one kept.
        size_t k = 0;
        std::optional<uint32_t> after;
        for (const ImpressionistStroke& s : last) {
            if (now.count(s.id)) {
                after = s.id;
                continue;
            }
            ASSERT_LT(k, removed.size());
            const RemovedStroke& r = removed[k++];
            EXPECT_EQ(r.stroke.id, s.id);
            EXPECT_EQ(r.stroke.centre, s.centre) << "not where the last frame painted it";
            EXPECT_EQ(r.stroke.end1, s.end1);
            EXPECT_EQ(r.stroke.colour, s.colour);
            EXPECT_EQ(r.after, after);
        }
        EXPECT_EQ(k, removed.size());
    }
}

TEST(ImpressionistCoherence, DisplayOrderKeepsOldStrokesAndSpreadsNewOnes) {
    const int w = 320, h = 240;
    const cv::Mat frame = texturedFrame(w, h);
    ImpressionistStrokeSet set(ImpressionistParams{}, 4);
    set.restart(frame);
    std::vector<uint32_t> before;
    for (const auto& s : set.strokes()) before.push_back(s.id);
    // A zoom that stretches the grid's gaps (1.41 px) past coverRadiusPx (1.55 px): the whole grid splits.
    const ImpressionistUpdateStats st = set.advance(frame, zoomFlow(w, h, 1.15f));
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
    // The gap rule lets the zooming grid spread until its gaps (spacing / sqrt 2) reach coverRadiusPx
    // before it splits, so the count may follow the content down to this before strokes are added.
    const double spreadFloor = 76800.0 * std::pow(params.spacingPx / std::sqrt(2.0) / params.coverRadiusPx, 2.0);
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
        EXPECT_GT(double(set.strokes().size()), spreadFloor);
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

// The deletion that mirrors the split rule needs, per stroke, what its removal would leave: the ear cutting
// must agree with re-triangulating the points without it, and refineMesh must flag exactly the strokes whose
// cavity stays within the scaled bound.
TEST(ImpressionistCoherence, RemovalCostIsTheRetriangulatedCavity) {
    const int w = 40, h = 40;
    cv::RNG rng(7);
    std::vector<glm::vec2> pts;
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 20; ++x)
            if (rng.uniform(0.f, 1.f) < 0.8f)
                pts.push_back({(float(x) + 0.5f) * 2.f + rng.uniform(-0.7f, 0.7f), (float(y) + 0.5f) * 2.f + rng.uniform(-0.7f, 0.7f)});
    // No refinement: a huge area bound (guards only at the corners) and a huge radius bound. The mesh on
    // its finest lattice, so that its tests see the points where the reference below does.
    RefineRules rules;
    rules.latticePerPx = DelaunayMesh::kLatticePerPx;
    rules.maxArea = 1e6f;
    rules.maxRadius = 1e3f;
    rules.redundantFraction = 0.5f;
    using Tri = std::array<std::pair<float, float>, 3>;
    const auto triangles = [&](const std::vector<glm::vec2>& p) {
        cv::Subdiv2D subdiv(cv::Rect(-1, -1, w + 3, h + 3));
        for (cv::Point2f c : {cv::Point2f(0, 0), cv::Point2f(float(w), 0), cv::Point2f(float(w), float(h)), cv::Point2f(0, float(h))})
            subdiv.insert(c);
        for (const glm::vec2& q : p) subdiv.insert(cv::Point2f(q.x, q.y));
        std::vector<cv::Vec6f> list;
        subdiv.getTriangleList(list);
        std::set<Tri> out;
        for (const cv::Vec6f& t : list) {
            Tri k{{{t[0], t[1]}, {t[2], t[3]}, {t[4], t[5]}}};
            bool inside = true;
            for (const auto& [x, y] : k) inside &= x >= 0.f && y >= 0.f && x <= float(w) && y <= float(h);
            if (!inside) continue;
            std::sort(k.begin(), k.end());
            out.insert(k);
        }
        return out;
    };
    const auto areaOf = [](const Tri& t) {
        return 0.5f * std::abs((t[1].first - t[0].first) * (t[2].second - t[0].second) -
                               (t[2].first - t[0].first) * (t[1].second - t[0].second));
    };
    const auto radiusOf = [&](const Tri& t) {
        const auto d = [](std::pair<float, float> a, std::pair<float, float> b) { return std::hypot(a.first - b.first, a.second - b.second); };
        return d(t[0], t[1]) * d(t[1], t[2]) * d(t[2], t[0]) / (4.f * areaOf(t));
    };
    const std::set<Tri> all = triangles(pts);
    std::vector<float> radii;  // the cavity's largest circumradius, per checked point
    std::vector<size_t> checked;
    for (size_t i = 0; i < pts.size(); i += 3) {
        if (pts[i].x < 4.f || pts[i].y < 4.f || pts[i].x > w - 4.f || pts[i].y > h - 4.f) continue;  // away from the corners' fans
        std::vector<glm::vec2> without = pts;
        without.erase(without.begin() + std::ptrdiff_t(i));
        float area = 0.f, radius = 0.f;
        std::set<std::pair<float, float>> corners;
        for (const Tri& t : triangles(without))
            if (!all.count(t)) {
                area = std::max(area, areaOf(t));
                radius = std::max(radius, radiusOf(t));
                corners.insert(t.begin(), t.end());
            }
        // The ring: the cavity's corners, in order around the removed point (the star is star-shaped from it).
        std::vector<glm::vec2> ring;
        for (const auto& [x, y] : corners) ring.push_back({x, y});
        std::sort(ring.begin(), ring.end(), [&](glm::vec2 a, glm::vec2 b) {
            return std::atan2(a.y - pts[i].y, a.x - pts[i].x) < std::atan2(b.y - pts[i].y, b.x - pts[i].x);
        });
        const RemovalCost cost = removalCost(pts[i], ring);
        EXPECT_NEAR(cost.maxArea, area, 1e-3f) << "point " << i;
        EXPECT_NEAR(cost.maxStrokeRadius, radius, 1e-3f) << "point " << i;
        EXPECT_EQ(cost.maxBorderArea, 0.f);
        radii.push_back(radius);
        checked.push_back(i);
    }
    ASSERT_GT(checked.size(), 60u);
    // refineMesh's flags, for a radius bound no triangle exceeds (nothing is added) and a removal bound that
    // some cavities meet and some do not.
    float widest = 0.f;
    for (const Tri& t : all) {
        bool corner = false;
        for (const auto& [x, y] : t) corner |= (x == 0.f || x == float(w)) && (y == 0.f || y == float(h));
        if (!corner) widest = std::max(widest, radiusOf(t));
    }
    std::vector<float> sorted = radii;
    std::sort(sorted.begin(), sorted.end());
    const float threshold = sorted[sorted.size() / 3] + 1e-4f;
    rules.maxRadius = 1.01f * widest;
    ASSERT_LT(threshold, rules.maxRadius);
    rules.redundantFraction = threshold / rules.maxRadius;
    const DelaunayRefinement mesh = refineMesh(pts, w, h, rules);
    ASSERT_TRUE(mesh.added.empty());
    ASSERT_EQ(mesh.removable.size(), pts.size());
    int removable = 0;
    for (size_t k = 0; k < checked.size(); ++k) {
        EXPECT_EQ(bool(mesh.removable[checked[k]]), radii[k] <= rules.redundantFraction * rules.maxRadius)
            << "point " << checked[k];
        removable += mesh.removable[checked[k]];
    }
    EXPECT_GT(removable, 0);
    EXPECT_LT(size_t(removable), checked.size());
}

namespace {

// The stroke count, step by step, of a set driven for `steps` frames by synthetic flow that disorders and
// squeezes the centres the way video does: sub-pixel jitter everywhere (uniform in +-0.15 px per axis: on
// its own it rarely clears the 0.2 px dead zone, added to the motions below it scatters them), a soft-edged "walker" 24 px
// across pacing back and forth at 1.5 px per frame (it sweeps up the centres ahead of it and leaves a
// trail behind), and the whole frame breathing: a zoom about the centre that expands by up to ~10% and
// compresses back, period 60 frames.
std::vector<size_t> noisyFlowCounts(const ImpressionistParams& params, int w, int h, int steps, uint64_t seed,
                                    ImpressionistStrokeSet* out = nullptr) {
    ImpressionistStrokeSet set(params, seed);
    set.place(w, h);
    cv::RNG rng(seed);
    cv::Mat flow(h, w, CV_32FC2);
    float walkerX = float(w) / 2.f;
    std::vector<size_t> counts{set.strokes().size()};
    for (int t = 0; t < steps; ++t) {
        rng.fill(flow, cv::RNG::UNIFORM, cv::Scalar(-0.15, -0.15), cv::Scalar(0.15, 0.15));
        const float v = std::sin(float(t) * 2.f * float(M_PI) / 80.f) >= 0.f ? 1.5f : -1.5f;
        const float zoom = 0.01f * std::sin(float(t) * 2.f * float(M_PI) / 60.f);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const float px = float(x) + 0.5f - float(w) / 2.f, py = float(y) + 0.5f - float(h) / 2.f;
                const float inside = std::clamp((12.f - std::hypot(float(x) + 0.5f - walkerX, py)) / 5.f, 0.f, 1.f);
                cv::Vec2f& d = flow.at<cv::Vec2f>(y, x);
                d[0] += v * inside + zoom * px;
                d[1] += zoom * py;
            }
        walkerX += v;
        set.moveAddDelete(flow);
        counts.push_back(set.strokes().size());
    }
    if (out) *out = std::move(set);
    return counts;
}

double meanOf(const std::vector<size_t>& v, size_t from, size_t to) {
    double sum = 0;
    for (size_t i = from; i < to; ++i) sum += double(v[i]);
    return sum / double(to - from);
}

}  // namespace

// The soak bar: over a long clip the count must level off, not creep. Under the paper's rules
// alone (area bound 2 px², closeness 0.25 px) every stretch splits the grid, whose triangles sit exactly at
// the bound, and a stirred region needs ~1.6x the grid's density to keep all its triangles that small,
// while no compression short of a collapse deletes anything: the count ratchets up. The default rules
// (params.hpp: coverRadiusPx, redundantFraction) bound the gaps instead and delete what the mesh does not
// need, so the count settles a little above the grid's, the frame stays covered, and ids stay unique.
TEST(ImpressionistCoherence, NoisyCompressingFlowKeepsTheCountBounded) {
    const int w = 64, h = 48, steps = 300;
    ImpressionistParams params;
    ASSERT_GT(params.redundantFraction, 0.f);
    for (uint64_t seed : {1u, 2u}) {
        ImpressionistStrokeSet set(params, seed);
        const std::vector<size_t> counts = noisyFlowCounts(params, w, h, steps, seed, &set);
        const double first = double(counts.front());
        const double early = meanOf(counts, 100, 200), late = meanOf(counts, 200, counts.size());
        const size_t most = *std::max_element(counts.begin(), counts.end());
        std::printf("seed %llu: %zu strokes at first, mean %.0f over steps 100-199, %.0f over 200-300, most %zu\n",
                    (unsigned long long)seed, counts.front(), early, late, most);
        EXPECT_LE(double(most), 1.5 * first) << "seed " << seed;
        EXPECT_LE(late, 1.06 * early) << "the count creeps (seed " << seed << ")";
        EXPECT_TRUE(noEmptyCell(set.strokes(), w, h)) << "seed " << seed;
        std::set<uint32_t> ids;
        for (const auto& s : set.strokes()) ids.insert(s.id);
        EXPECT_EQ(ids.size(), set.strokes().size());
    }
    // The same flow under the paper's rules alone piles strokes up well past that (2.9x here).
    ImpressionistParams paper = params;
    paper.coverRadiusPx = 0.f;
    paper.redundantFraction = 0.f;
    const std::vector<size_t> counts = noisyFlowCounts(paper, w, h, steps, 1);
    std::printf("paper's rules: mean %.0f over steps 100-199, %.0f over 200-300, most %zu\n", meanOf(counts, 100, 200),
                meanOf(counts, 200, counts.size()), *std::max_element(counts.begin(), counts.end()));
    EXPECT_GT(double(*std::max_element(counts.begin(), counts.end())), 2.0 * double(counts.front()));
}

// The bookkeeping splits over the pool (the flow step, the first split test, the edge list, the removable
// flags beside the drawing order and the closeness test, the prune's marks): one thread and two must give
// the same strokes, in the same order, frame after frame. 640x480 (~77k strokes) gives every split two
// threads' worth of work; the flow converges on the left (closeness deletions), diverges on the right
// (new strokes) and jitters everywhere (prunes).
TEST(ImpressionistCoherence, OneThreadAndTwoGiveTheSameStrokes) {
    const int w = 640, h = 480, frames = 3;
    const ImpressionistParams params;
    ASSERT_GT(params.redundantFraction, 0.f);
    struct Run {
        std::vector<std::vector<ImpressionistStroke>> strokes;
        size_t added = 0, deleted = 0;
    };
    const auto run = [&](size_t threads) {
        WorkerPool pool(threads);
        UsePool use(pool);
        ImpressionistStrokeSet set(params, 5);
        set.place(w, h);
        cv::RNG rng(5);
        cv::Mat flow(h, w, CV_32FC2);
        Run r;
        for (int f = 0; f < frames; ++f) {
            convergingAndDivergingFlow(rng, flow);
            const ImpressionistUpdateStats st = set.moveAddDelete(flow);
            r.added += st.added;
            r.deleted += st.deleted;
            r.strokes.push_back(set.strokes());
        }
        return r;
    };
    const Run one = run(1), two = run(2);
    std::printf("%zu strokes after %d frames, %zu added, %zu deleted\n", one.strokes.back().size(), frames, one.added, one.deleted);
    EXPECT_GT(one.added, 1000u);
    EXPECT_GT(one.deleted, 1000u);
    EXPECT_EQ(one.added, two.added);
    EXPECT_EQ(one.deleted, two.deleted);
    for (int f = 0; f < frames; ++f) {
        ASSERT_EQ(one.strokes[size_t(f)].size(), two.strokes[size_t(f)].size()) << "frame " << f;
        for (size_t i = 0; i < one.strokes[size_t(f)].size(); ++i) {
            const ImpressionistStroke &a = one.strokes[size_t(f)][i], &b = two.strokes[size_t(f)][i];
            ASSERT_EQ(a.id, b.id) << "frame " << f << ", stroke " << i;
            ASSERT_EQ(a.centre.x, b.centre.x) << "frame " << f << ", stroke " << i;
            ASSERT_EQ(a.centre.y, b.centre.y) << "frame " << f << ", stroke " << i;
        }
    }
}

// advance() shades the strokes that stay while the mesh works, and the new ones after it: the same
// strokes, shaded the same, and the same strokes taken out (as the last frame painted them) as the mesh's
// steps followed by shade(), on one thread and on several. The flow converges on the left (closeness
// deletions, so some shaded strokes go), diverges on the right (new strokes) and jitters everywhere;
// each frame is another texture, so every stroke's shading changes.
TEST(ImpressionistCoherence, ShadedBesideTheMeshAsAfterIt) {
    const int w = 480, h = 360, frames = 3;
    const ImpressionistParams params;
    const auto fields = [](const ImpressionistStroke& s) {
        return std::tuple(s.id, s.centre, s.direction, s.end1, s.end2, s.colour, s.sampledColour, s.heading, s.reach1,
                          s.reach2, s.length, s.radius);
    };
    struct Run {
        std::vector<std::vector<ImpressionistStroke>> strokes;
        std::vector<std::vector<RemovedStroke>> removed;
        size_t added = 0, deleted = 0, movedOut = 0;
    };
    // beside: advance(); else moveAddDelete() and then shade().
    const auto run = [&](size_t threads, bool beside) {
        WorkerPool pool(threads);
        UsePool use(pool);
        ImpressionistStrokeSet set(params, 6);
        cv::RNG rng(6);
        cv::Mat frame(h, w, CV_8UC3), flow(h, w, CV_32FC2);
        rng.fill(frame, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(255));
        set.restart(frame);
        Run r;
        for (int f = 0; f < frames; ++f) {
            rng.fill(frame, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(255));
            cv::GaussianBlur(frame, frame, cv::Size(0, 0), 2.0);
            convergingAndDivergingFlow(rng, flow);
            std::vector<RemovedStroke> removed;
            ImpressionistUpdateStats st;
            if (beside) {
                st = set.advance(flow, ImpressionistStrokeSet::kNoMotion, [&] { return set.prepareShading(frame); },
                                 &removed);
            } else {
                st = set.moveAddDelete(flow, ImpressionistStrokeSet::kNoMotion, &removed);
                set.shade(set.prepareShading(frame));
            }
            r.added += st.added;
            r.deleted += st.deleted;
            r.movedOut += st.movedOut;
            r.strokes.push_back(set.strokes());
            r.removed.push_back(std::move(removed));
        }
        return r;
    };
    const Run after = run(1, false);
    EXPECT_GT(after.added, 1000u);
    EXPECT_GT(after.deleted, 1000u);
    EXPECT_GT(after.movedOut, 100u);
    for (const size_t threads : {1, 2, 3}) {
        const Run beside = run(threads, true);
        EXPECT_EQ(beside.added, after.added) << threads << " threads";
        EXPECT_EQ(beside.deleted, after.deleted) << threads << " threads";
        for (int f = 0; f < frames; ++f) {
            const auto &a = after.strokes[size_t(f)], &b = beside.strokes[size_t(f)];
            ASSERT_EQ(a.size(), b.size()) << threads << " threads, frame " << f;
            for (size_t i = 0; i < a.size(); ++i)
                ASSERT_TRUE(fields(a[i]) == fields(b[i])) << threads << " threads, frame " << f << ", stroke " << i;
            const auto &ra = after.removed[size_t(f)], &rb = beside.removed[size_t(f)];
            ASSERT_EQ(ra.size(), rb.size()) << threads << " threads, frame " << f;
            for (size_t i = 0; i < ra.size(); ++i) {
                ASSERT_TRUE(fields(ra[i].stroke) == fields(rb[i].stroke))
                    << threads << " threads, frame " << f << ", taken out " << i << ": not as last painted";
                ASSERT_EQ(ra[i].after, rb[i].after);
            }
        }
    }
}

// What makes the shading throws: advance() passes it on, on one thread and on two, and waits for no
// shading that will not come.
TEST(ImpressionistCoherence, AShadingThatThrowsReachesTheCaller) {
    const int w = 160, h = 120;
    for (const size_t threads : {1, 2}) {
        WorkerPool pool(threads);
        UsePool use(pool);
        ImpressionistStrokeSet set(ImpressionistParams{}, 7);
        set.restart(texturedFrame(w, h));
        EXPECT_THROW(set.advance(constantFlow(w, h, 0.5f, 0.f), ImpressionistStrokeSet::kNoMotion,
                                 []() -> ImpressionistShading { throw Error("no fields"); }),
                     Error);
    }
}

TEST(ImpressionistDelaunay, InsertionOrderIsTheSortedKeysWithTiesByIndex) {
    // A grid (many points in each Morton cell of a quarter pixel: ties) and random points over a frame
    // wider than 16 bits of the key's lattice would take (the key clamps), in one list.
    std::vector<glm::vec2> points;
    for (int y = 0; y < 60; ++y)
        for (int x = 0; x < 80; ++x) points.push_back({float(x) * 8.f + 0.1f * float(x % 3), float(y) * 8.f});
    for (int k = 0; k < 3000; ++k) points.push_back(points[size_t(k * 7) % points.size()]);  // exact duplicates
    cv::RNG rng(5);
    for (int k = 0; k < 20000; ++k) points.push_back({rng.uniform(0.f, 17000.f), rng.uniform(0.f, 480.f)});
    std::vector<std::pair<uint64_t, int>> reference;
    for (int i = 0; i < int(points.size()); ++i) reference.push_back({insertionKey(i, points[size_t(i)]), i});
    std::sort(reference.begin(), reference.end());
    const std::vector<int> order = insertionOrder(points);
    ASSERT_EQ(order.size(), reference.size());
    std::set<uint64_t> rounds;
    for (size_t k = 0; k < order.size(); ++k) {
        ASSERT_EQ(order[k], reference[k].second) << "position " << k;
        rounds.insert(reference[k].first >> 32);
    }
    EXPECT_EQ(rounds.size(), 3u) << "the three rounds, the sparse ones first";
    EXPECT_TRUE(insertionOrder({}).empty());
}

namespace {

// A refinement's edges and removable flags by position, so that two meshes that list their triangles in
// another order compare: the edges as sorted position pairs (each as often as listed), and the removable
// points' positions.
struct RefinementByPlace {
    std::multiset<std::pair<std::pair<float, float>, std::pair<float, float>>> edges;
    std::multiset<std::pair<float, float>> removable;
};

RefinementByPlace byPlace(const std::vector<glm::vec2>& points, const DelaunayRefinement& r) {
    const auto at = [&](int i) {
        const glm::vec2 p = size_t(i) < points.size() ? points[size_t(i)] : r.added[size_t(i) - points.size()];
        return std::pair(p.x, p.y);
    };
    RefinementByPlace out;
    for (const auto& [a, b] : r.edges) out.edges.insert(std::minmax(at(a), at(b)));
    for (size_t i = 0; i < r.removable.size(); ++i)
        if (r.removable[i]) out.removable.insert(at(int(i)));
    return out;
}

}  // namespace

// The mesh kept from frame to frame gives what a fresh triangulation of the same points gives, frame after
// frame: the strokes' centres drift, pan, fold past each other and leave the frame, some are deleted, the
// added points join them, and a new stroke now and then has no vertex yet. A pan too fast to follow
// makes the mesh afresh; every other frame moves the last one's.
TEST(ImpressionistCoherence, TheKeptMeshRefinesAsAFreshOne) {
    const int w = 96, h = 72;
    RefineRules rules;
    rules.maxArea = 2.f;
    rules.maxRadius = 1.55f;
    rules.redundantFraction = 0.85f;
    std::mt19937 rng(2011);
    std::uniform_real_distribution<float> ux(0.f, float(w)), uy(0.f, float(h));
    // No two points on one lattice site: which of them has the vertex is the one thing a kept mesh
    // (the one that had it) and a fresh one (the first inserted) may decide differently.
    std::set<std::pair<long, long>> sites;
    const auto freeSite = [&](glm::vec2 p) {
        return sites.insert({std::lround(p.x * rules.latticePerPx), std::lround(p.y * rules.latticePerPx)}).second;
    };
    // Random points, and on the right the stroke grid (2 px apart, every quad cocircular), which stays
    // put but for the pans.
    std::vector<glm::vec2> points;
    for (float y = 1.f; y < float(h); y += 2.f)
        for (float x = float(w) / 2.f + 1.f; x < float(w); x += 2.f)
            if (freeSite({x, y})) points.emplace_back(x, y);
    while (points.size() < 2400)
        if (const glm::vec2 p(ux(rng) / 2.f, uy(rng)); freeSite(p)) points.push_back(p);
    std::vector<int> vertices;
    StrokeMesh kept(w, h);
    std::normal_distribution<float> jitter(0.f, 0.05f), fold(0.f, 4.f);
    size_t compared = 0;
    for (int frame = 0; frame < 9; ++frame) {
        const DelaunayRefinement fresh = refineMesh(points, w, h, rules);
        const DelaunayRefinement ours = kept.refine(points, vertices, rules);
        // Made afresh on the first frame and after the fast pan only.
        EXPECT_EQ(ours.keptMesh, frame != 0 && frame != 7) << "frame " << frame;
        ASSERT_EQ(ours.vertex.size(), points.size() + ours.added.size());
        ASSERT_EQ(fresh.removable.size(), ours.removable.size());
        const RefinementByPlace a = byPlace(points, ours), b = byPlace(points, fresh);
        EXPECT_TRUE(a.edges == b.edges) << "frame " << frame;
        EXPECT_TRUE(ours.added == fresh.added) << "frame " << frame << ": " << ours.added.size() << " against " << fresh.added.size();
        EXPECT_TRUE(a.removable == b.removable) << "frame " << frame;
        compared += ours.edges.size();
        // The next frame's points: these and the added ones, less some deleted, moved; each keeps its vertex.
        std::vector<glm::vec2> next;
        std::vector<int> nextVertices;
        sites.clear();
        for (size_t i = 0; i < ours.vertex.size(); ++i) {
            if (rng() % 50 == 0) continue;  // deleted
            glm::vec2 p = i < points.size() ? points[i] : ours.added[i - points.size()];
            if (frame == 6) p += glm::vec2(2.f, 1.f);  // a pan too fast to follow
            else if (frame % 3 == 1) p += glm::vec2(0.375f, 0.1875f);  // a slow pan, which pushes some out
            else if (p.x < float(w) / 2.f) p += glm::vec2(jitter(rng), jitter(rng));
            if (frame >= 4 && rng() % 40 == 0) p += glm::vec2(fold(rng), fold(rng));  // past its neighbours
            if (!(p.x >= 0.f && p.y >= 0.f && p.x < float(w) && p.y < float(h)) || !freeSite(p)) continue;
            next.push_back(p);
            nextVertices.push_back(rng() % 200 == 0 ? -1 : ours.vertex[i]);
        }
        points = std::move(next);
        vertices = std::move(nextVertices);
    }
    EXPECT_GT(compared, 9u * 9000u);
    EXPECT_THROW(kept.refine(points, std::vector<int>(3, -1), rules), Error);  // vertices for other points
}
