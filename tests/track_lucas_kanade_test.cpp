// The core's pyramidal Lucas-Kanade (track/lucas_kanade.hpp) on real photos moved by known sub-pixel
// shifts and an affine warp, and side by side with OpenCV's calcOpticalFlowPyrLK (the reference it
// follows) on the same points: positions, lost points and the forward-backward verdict.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "track/corners.hpp"
#include "track/lucas_kanade.hpp"
#include "support/gpu_test.hpp"

using namespace impasto;

namespace {

// The photo moved by the affine map `a` (a point p goes to a * p), resampled bicubically.
cv::Mat moved(const cv::Mat& grey, const cv::Matx23d& a) {
    cv::Mat out;
    cv::warpAffine(grey, out, a, grey.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
    return out;
}

cv::Point2f apply(const cv::Matx23d& a, cv::Point2f p) {
    return {float(a(0, 0) * p.x + a(0, 1) * p.y + a(0, 2)), float(a(1, 0) * p.x + a(1, 1) * p.y + a(1, 2))};
}

std::vector<cv::Point2f> corners(const cv::Mat& grey, int count) {
    CornerParams c;
    c.maxCorners = count;
    CornerBuffers buffers;
    return detectHarrisCorners(grey, c, buffers).points;
}

struct Tracked {
    std::vector<cv::Point2f> to;
    std::vector<uint8_t> ok;
};

Tracked ours(const cv::Mat& a, const cv::Mat& b, const std::vector<cv::Point2f>& from, const LkParams& p) {
    LkPyramid pa, pb;
    buildLkPyramid(a, p.window, p.maxLevel, pa);
    buildLkPyramid(b, p.window, p.maxLevel, pb);
    Tracked t;
    trackLucasKanade(pa, pb, from, t.to, t.ok, p);
    return t;
}

Tracked opencv(const cv::Mat& a, const cv::Mat& b, const std::vector<cv::Point2f>& from, const LkParams& p) {
    Tracked t;
    std::vector<float> error;
    cv::calcOpticalFlowPyrLK(a, b, from, t.to, t.ok, error, cv::Size(p.window, p.window), p.maxLevel,
                             cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, p.maxIterations,
                                              p.epsilon));
    return t;
}

// The share of found points (away from the frame edge, which the warp fills by reflection) within
// `px` of where the map sends them, and the share found at all.
struct Accuracy {
    double within = 0, found = 0;
    int points = 0;
};
Accuracy accuracy(const std::vector<cv::Point2f>& from, const Tracked& t, const cv::Matx23d& a, cv::Size size,
                  float px) {
    Accuracy r;
    int found = 0, good = 0;
    for (size_t i = 0; i < from.size(); ++i) {
        const cv::Point2f truth = apply(a, from[i]);
        if (truth.x < 12 || truth.y < 12 || truth.x > float(size.width) - 13 || truth.y > float(size.height) - 13)
            continue;
        ++r.points;
        if (!t.ok[i]) continue;
        ++found;
        const cv::Point2f d = t.to[i] - truth;
        good += std::hypot(d.x, d.y) <= px;
    }
    r.within = found ? double(good) / found : 0.0;
    r.found = r.points ? double(found) / r.points : 0.0;
    return r;
}

TEST(LucasKanade, RecoversSubPixelShiftsOfRealPhotos) {
    const cv::Size size(640, 480);
    for (const char* photo : {"fruits.jpg", "aero3.jpg", "baboon.jpg"}) {
        const cv::Mat a = impasto::testing::greyPhoto(photo, size);
        ASSERT_FALSE(a.empty()) << photo;
        const std::vector<cv::Point2f> from = corners(a, 500);
        ASSERT_GT(from.size(), 100u) << photo;
        for (const cv::Point2d shift : {cv::Point2d(0.37, -0.81), cv::Point2d(2.5, 1.25), cv::Point2d(-7.3, 4.6)}) {
            const cv::Matx23d m(1, 0, shift.x, 0, 1, shift.y);
            const Accuracy r = accuracy(from, ours(a, moved(a, m), from, LkParams{}), m, size, 0.1f);
            std::printf("%-18s shift (%5.2f, %5.2f): %.3f within 0.1 px, %.3f found\n", photo, shift.x, shift.y,
                        r.within, r.found);
            EXPECT_GE(r.within, 0.95) << photo << " shift " << shift;
            EXPECT_GE(r.found, 0.97) << photo << " shift " << shift;
        }
    }
}

TEST(LucasKanade, FollowsAnAffineWarpOfARealPhoto) {
    const cv::Size size(1024, 768);
    const cv::Mat a = impasto::testing::greyPhoto("fruits.jpg", size);
    ASSERT_FALSE(a.empty());
    // 2 degrees of roll and 2% zoom about the centre, and a pan of (6.4, -3.7) px.
    cv::Matx23d m = cv::getRotationMatrix2D(cv::Point2f(512, 384), 2.0, 1.02);
    m(0, 2) += 6.4;
    m(1, 2) -= 3.7;
    const std::vector<cv::Point2f> from = corners(a, 500);
    const Accuracy r = accuracy(from, ours(a, moved(a, m), from, LkParams{}), m, size, 0.25f);
    std::printf("affine: %.3f within 0.25 px, %.3f found of %d\n", r.within, r.found, r.points);
    EXPECT_GE(r.within, 0.9);
    EXPECT_GE(r.found, 0.95);
}

TEST(LucasKanade, AgreesWithOpenCvOnTheSamePoints) {
    const cv::Size size(1024, 768);
    for (const char* photo : {"fruits.jpg", "leuvenB.jpg", "baboon.jpg"}) {
        const cv::Mat a = impasto::testing::greyPhoto(photo, size);
        ASSERT_FALSE(a.empty()) << photo;
        cv::Matx23d m = cv::getRotationMatrix2D(cv::Point2f(500, 400), -1.5, 0.98);
        m(0, 2) += 9.0;
        m(1, 2) += 5.5;
        const cv::Mat b = moved(a, m);
        const std::vector<cv::Point2f> from = corners(a, 500);
        // Points off the frame too, which both must lose.
        std::vector<cv::Point2f> points = from;
        points.push_back({-40.f, 100.f});
        points.push_back({1100.f, 300.f});
        const LkParams p;  // the curly style's: window 21, 3 levels, 30 steps, 0.01 px
        const Tracked mine = ours(a, b, points, p), theirs = opencv(a, b, points, p);
        // Forward-backward as the tracker runs it: each result tracked back.
        const Tracked mineBack = ours(b, a, mine.to, p), theirsBack = opencv(b, a, theirs.to, p);
        int both = 0, close = 0, same = 0, statusSame = 0, fbSame = 0;
        double worst = 0;
        for (size_t i = 0; i < points.size(); ++i) {
            statusSame += mine.ok[i] == theirs.ok[i];
            const bool fbMine = mine.ok[i] && mineBack.ok[i] && cv::norm(mineBack.to[i] - points[i]) <= 1.0;
            const bool fbTheirs = theirs.ok[i] && theirsBack.ok[i] && cv::norm(theirsBack.to[i] - points[i]) <= 1.0;
            fbSame += fbMine == fbTheirs;
            if (!mine.ok[i] || !theirs.ok[i]) continue;
            ++both;
            const double d = cv::norm(mine.to[i] - theirs.to[i]);
            close += d <= 0.001;
            same += d == 0;
            worst = std::max(worst, d);
        }
        const double n = double(points.size());
        std::printf("%-12s %zu points: %.3f within 0.001 px of OpenCV (%.3f the same floats, at most %.5f px off), "
                    "status agrees %.3f, forward-backward %.3f\n",
                    photo, points.size(), double(close) / both, double(same) / both, worst, statusSame / n, fbSame / n);
        // The same fixed-point sums as OpenCV's; what is left is the order of its float accumulation.
        EXPECT_EQ(close, both) << photo;
        EXPECT_EQ(statusSame, int(points.size())) << photo;
        EXPECT_EQ(fbSame, int(points.size())) << photo;
        EXPECT_FALSE(mine.ok[points.size() - 2]);
        EXPECT_FALSE(mine.ok[points.size() - 1]);
    }
}

TEST(LucasKanade, LosesPointsWithoutTexture) {
    cv::Mat flat(240, 320, CV_8U, cv::Scalar(128));
    cv::rectangle(flat, cv::Rect(200, 60, 80, 80), cv::Scalar(40), cv::FILLED);
    const std::vector<cv::Point2f> points{{60.f, 120.f}, {240.f, 100.f}, {200.f, 100.f}, {200.f, 60.f}};
    const Tracked mine = ours(flat, flat, points, LkParams{});
    // A flat area and the square's inside: no gradient at all; along one edge: one direction only.
    EXPECT_FALSE(mine.ok[0]);
    EXPECT_FALSE(mine.ok[1]);
    EXPECT_FALSE(mine.ok[2]);
    // The corner of the square has both: found, where it was.
    ASSERT_TRUE(mine.ok[3]);
    EXPECT_LT(cv::norm(mine.to[3] - points[3]), 0.05);
}

TEST(LucasKanade, RefinesFromAnInitialGuessOnOneLevel) {
    // The SIFT tracker's refinement: window 11, no pyramid, started from a guess a pixel or so off.
    const cv::Mat a = impasto::testing::greyPhoto("fruits.jpg", cv::Size(640, 480));
    ASSERT_FALSE(a.empty());
    const cv::Matx23d m(1, 0, 8.3, 0, 1, -6.6);
    const cv::Mat b = moved(a, m);
    const std::vector<cv::Point2f> from = corners(a, 300);
    LkParams p;
    p.window = 11;
    p.maxLevel = 0;
    p.useInitialFlow = true;
    LkPyramid pa, pb;
    buildLkPyramid(a, p.window, 0, pa);
    buildLkPyramid(b, p.window, 0, pb);
    Tracked t;
    for (size_t i = 0; i < from.size(); ++i)
        t.to.push_back(apply(m, from[i]) + cv::Point2f(i % 2 ? 1.2f : -0.9f, i % 3 ? 0.8f : -1.1f));
    trackLucasKanade(pa, pb, from, t.to, t.ok, p);
    const Accuracy r = accuracy(from, t, m, a.size(), 0.1f);
    std::printf("initial guess: %.3f within 0.1 px, %.3f found\n", r.within, r.found);
    EXPECT_GE(r.within, 0.95);
    EXPECT_GE(r.found, 0.95);
    // Without the guess one level of window 11 cannot reach a 10 px move: the guess is what is used.
    p.useInitialFlow = false;
    trackLucasKanade(pa, pb, from, t.to, t.ok, p);
    EXPECT_LT(accuracy(from, t, m, a.size(), 0.1f).within, 0.5);
}

}  // namespace
