// Litwinowicz 1997 §3.A and Appendix A: strokes grow from their centres until an edge.
#include <cmath>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "base/params.hpp"
#include "strokes/impressionist_clipping.hpp"

using namespace impasto;

namespace {

// Dark left half, bright right half: the edge is the line x = 32 (between pixels 31 and 32).
cv::Mat stepEdge() {
    cv::Mat rgb(32, 64, CV_8UC3, cv::Scalar(30, 30, 30));
    rgb(cv::Rect(32, 0, 32, 32)).setTo(cv::Scalar(220, 220, 220));
    return rgb;
}

ImpressionistStroke horizontalStroke(float cx, float length) {
    ImpressionistStroke s;
    s.centre = {cx, 16.f};
    s.length = length;
    s.radius = 1.75f;
    setAngle(s, 0.f);  // end1 towards +x
    return s;
}

}  // namespace

TEST(ImpressionistClipping, IntensityUsesThePapersWeights) {
    cv::Mat rgb(1, 1, CV_8UC3, cv::Scalar(100, 200, 50));
    EXPECT_NEAR(impressionistIntensity(rgb).at<float>(0, 0), (30.f * 100 + 59.f * 200 + 11.f * 50) / 100.f, 1e-3f);
}

TEST(ImpressionistClipping, StopsAtAnEdgeAsAppendixAWrites) {
    const ImpressionistParams p;
    const cv::Mat mag = clippingMagnitude(impressionistIntensity(stepEdge()), p.clipBlurSigma);
    ImpressionistStroke s = horizontalStroke(29.f, 10.f);  // 3 px left of the edge
    clipStroke(s, mag, p);
    EXPECT_NEAR(s.end1.x, 32.f, 1.f);  // grown towards the edge, stopped on it
    EXPECT_EQ(s.end1.y, 16.f);
    // Appendix A stops at the first decrease: walking away from the edge the magnitude falls at once.
    EXPECT_EQ(s.end2, s.centre);
}

TEST(ImpressionistClipping, PeaksOnlyReadingGrowsFullLengthAwayFromTheEdge) {
    ImpressionistParams p;
    p.clipAtPeaksOnly = true;
    const cv::Mat mag = clippingMagnitude(impressionistIntensity(stepEdge()), p.clipBlurSigma);
    ImpressionistStroke s = horizontalStroke(29.f, 10.f);
    clipStroke(s, mag, p);
    EXPECT_NEAR(s.end1.x, 32.f, 1.f);
    EXPECT_NEAR(s.end2.x, 24.f, 1e-4f);  // the full half length on the other side
}

TEST(ImpressionistClipping, FlatImageGivesFullLengthIncludingTheFractionalStep) {
    const ImpressionistParams p;
    cv::Mat flat(32, 64, CV_8UC3, cv::Scalar(90, 90, 90));
    const cv::Mat mag = clippingMagnitude(impressionistIntensity(flat), p.clipBlurSigma);
    ImpressionistStroke s = horizontalStroke(20.f, 7.f);
    setAngle(s, 0.3f);
    clipStroke(s, mag, p);
    EXPECT_NEAR(glm::distance(s.end1, s.centre), 3.5f, 1e-4f);
    EXPECT_NEAR(glm::distance(s.end2, s.centre), 3.5f, 1e-4f);
}

TEST(ImpressionistClipping, EndsNeverCrossTheCentre) {
    // A bright one-pixel line through the centre: the magnitude falls both ways right away, so the stroke
    // is clipped to nothing and the renderer draws just the disc of its radius.
    const ImpressionistParams p;
    cv::Mat rgb(32, 64, CV_8UC3, cv::Scalar(0, 0, 0));
    for (int x : {26, 32}) rgb.col(x).setTo(cv::Scalar(255, 255, 255));
    const cv::Mat mag = clippingMagnitude(impressionistIntensity(rgb), 0.f);
    for (float cx = 20.f; cx < 40.f; cx += 0.37f) {
        ImpressionistStroke s = horizontalStroke(cx, 9.f);
        clipStroke(s, mag, p);
        EXPECT_GE(s.end1.x - s.centre.x, 0.f);
        EXPECT_GE(s.centre.x - s.end2.x, 0.f);
        EXPECT_LE(s.end1.x - s.end2.x, 9.f + 1e-4f);
    }
}

TEST(ImpressionistClipping, ClipOffGivesTheUnclippedEnds) {
    ImpressionistParams p;
    p.clip = false;
    ImpressionistStroke s = horizontalStroke(29.f, 10.f);
    setAngle(s, float(M_PI / 4));
    clipStroke(s, cv::Mat(), p);
    const glm::vec2 d{std::cos(float(M_PI / 4)), std::sin(float(M_PI / 4))};
    EXPECT_NEAR(glm::distance(s.end1, s.centre + 5.f * d), 0.f, 1e-5f);
    EXPECT_NEAR(glm::distance(s.end2, s.centre - 5.f * d), 0.f, 1e-5f);
}

TEST(ImpressionistClipping, RunningReachBlendsAMovedStoppingStep) {
    // A ridge of magnitude at x = 14 stops a horizontal stroke centred at x = 10.5 after 4 px (the samples at
    // 13.5 and 14.5 tie, the one at 15.5 is lower); moved to x = 13 by noise, after 3 px. Blended with
    // weight 0.5, the reach goes halfway.
    const auto ridgeAt = [](int x0) {
        cv::Mat m(20, 30, CV_32F);
        for (int y = 0; y < m.rows; ++y)
            for (int x = 0; x < m.cols; ++x) m.at<float>(y, x) = 10.f - std::abs(float(x) + 0.5f - float(x0));
        return m;
    };
    ImpressionistParams p;
    ImpressionistStroke s;
    s.centre = {10.5f, 10.5f};
    s.length = 10.f;
    setAngle(s, 0.f);
    const Following following{5.f, 0.5f};
    clipStroke(s, ridgeAt(14), p, following);
    EXPECT_NEAR(s.end1.x - s.centre.x, 4.f, 1e-4f);
    clipStroke(s, ridgeAt(13), p, following);
    EXPECT_NEAR(s.end1.x - s.centre.x, 3.5f, 1e-4f);
    clipStroke(s, ridgeAt(13), p);  // no following: the paper's clip of this frame alone
    EXPECT_NEAR(s.end1.x - s.centre.x, 3.f, 1e-4f);
}
