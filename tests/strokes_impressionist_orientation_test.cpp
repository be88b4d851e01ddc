// Litwinowicz 1997 §3.B: strokes normal to the gradient, near-zero gradients filled from around them.
#include <chrono>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/params.hpp"
#include "strokes/impressionist_clipping.hpp"
#include "strokes/impressionist_orientation.hpp"

using namespace impasto;

namespace {

// Axial difference of two angles in degrees, in [0, 90].
float axialDiffDeg(float a, float b) {
    float d = std::fmod(std::abs(a - b) * float(180.0 / M_PI), 180.f);
    return std::min(d, 180.f - d);
}

// Stripes running along `bandDeg`, with a flat band of half-width `flatHalf` px through the image centre.
cv::Mat stripesAroundAFlatBand(int w, int h, float bandDeg, float flatHalf) {
    cv::Mat rgb(h, w, CV_8UC3);
    const float a = bandDeg * float(M_PI / 180.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float across = -(x + 0.5f - w / 2.f) * std::sin(a) + (y + 0.5f - h / 2.f) * std::cos(a);
            const float v = std::abs(across) < flatHalf ? 128.f : 128.f + 80.f * std::sin(float(2 * M_PI) * across / 12.f);
            rgb.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(v), uchar(v), uchar(v));
        }
    return rgb;
}

}  // namespace

TEST(ImpressionistOrientation, StrokesFollowAnEdge) {
    cv::Mat rgb(64, 64, CV_8UC3, cv::Scalar(20, 20, 20));
    rgb(cv::Rect(32, 0, 32, 64)).setTo(cv::Scalar(230, 230, 230));  // vertical edge: gradient along x
    const ImpressionistParams p;
    const cv::Mat dirs = orientationField(impressionistIntensity(rgb), p, GradientFill::ThinPlate);
    for (float y : {10.f, 32.f, 50.f})
        for (float x : {29.f, 32.f, 35.f}) EXPECT_LT(axialDiffDeg(sampleStrokeAngle(dirs, {x, y}), float(M_PI / 2)), 1.f);
}

TEST(ImpressionistOrientation, WiderBlurIsFourPixelsOfRadiusMore) {
    ImpressionistParams p;
    p.clipBlurSigma = 1.5f;
    // B-spline radius 2√3 σ: 5.2 px + 4 px = 9.2 px -> σ 2.65.
    EXPECT_NEAR(orientationBlurSigma(p), 1.5f + 4.f / (2.f * std::sqrt(3.f)), 1e-6f);
}

class FlatBandFill : public ::testing::TestWithParam<GradientFill> {};

TEST_P(FlatBandFill, FillsAFlatAreaWithTheSurroundingDirection) {
    const float bandDeg = 30.f;
    const cv::Mat rgb = stripesAroundAFlatBand(160, 160, bandDeg, 18.f);
    const ImpressionistParams p;
    const cv::Mat intensity = impressionistIntensity(rgb);
    const cv::Mat nearZero = nearZeroGradientMask(orientationGradient(intensity, p), p.nearZeroGradient);
    ASSERT_EQ(nearZero.at<uint8_t>(80, 80), 255);  // the band's middle has no usable gradient
    ASSERT_GT(cv::countNonZero(nearZero), 1500);
    const cv::Mat dirs = orientationField(intensity, p, GetParam());
    const float want = bandDeg * float(M_PI / 180.0);
    for (float t = -40.f; t <= 40.f; t += 10.f) {
        const glm::vec2 at{80.f + t * std::cos(want), 80.f + t * std::sin(want)};
        EXPECT_LT(axialDiffDeg(sampleStrokeAngle(dirs, at), want), 8.f) << at.x << "," << at.y;
    }
    // Outside the band the strokes run along the stripes too.
    EXPECT_LT(axialDiffDeg(sampleStrokeAngle(dirs, {80.f - 40.f * std::sin(want), 80.f + 40.f * std::cos(want)}), want), 5.f);
}

INSTANTIATE_TEST_SUITE_P(BothFills, FlatBandFill, ::testing::Values(GradientFill::ThinPlate, GradientFill::PullPush));

// The near-zero test on a noisy frame: the gain is the measured spread of the gradient of pure noise,
// and the threshold is the paper's until the noise's own gradient, times directionToNoise, exceeds it.
TEST(ImpressionistOrientation, NearZeroThresholdFollowsTheNoisesOwnGradient) {
    ImpressionistParams p;
    cv::Mat noise(480, 640, CV_32F);
    cv::RNG rng(7);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
    const cv::Mat gradient = orientationGradient(noise, p);
    cv::Scalar mean, spread;
    cv::meanStdDev(gradient, mean, spread);
    const float gain = gradientNoiseGain(p);
    EXPECT_NEAR(spread[0], gain, 0.05 * gain);
    EXPECT_NEAR(spread[1], gain, 0.05 * gain);

    EXPECT_EQ(nearZeroThreshold(p, -1.0), p.nearZeroGradient);  // not measured: the paper's
    EXPECT_EQ(nearZeroThreshold(p, 0.2), p.nearZeroGradient);   // a clean frame: the paper's
    EXPECT_FLOAT_EQ(nearZeroThreshold(p, 3.0), p.directionToNoise * gain * 3.f);
    p.directionToNoise = 0.f;
    EXPECT_EQ(nearZeroThreshold(p, 3.0), p.nearZeroGradient);
}

TEST(ImpressionistOrientation, ConstantAngleOption) {
    ImpressionistParams p;
    p.constantAngle = true;
    std::vector<ImpressionistStroke> s(1);
    s[0].dAngle = 0.1f;
    orientStrokes(s, cv::Mat(), p);
    EXPECT_NEAR(s[0].angle, float(M_PI / 4) + 0.1f, 1e-6f);
}

TEST(ImpressionistOrientation, TimingsOnAPhotoAt640x480) {
    cv::Mat bgr = cv::imread("/usr/share/doc/opencv-doc/examples/data/fruits.jpg");
    if (bgr.empty()) GTEST_SKIP() << "opencv-doc sample data not installed";
    cv::Mat rgb;
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    cv::resize(rgb, rgb, cv::Size(640, 480), 0, 0, cv::INTER_AREA);
    const ImpressionistParams p;
    const cv::Mat intensity = impressionistIntensity(rgb);
    for (GradientFill fill : {GradientFill::ThinPlate, GradientFill::PullPush}) {
        double best = 1e9;
        cv::Mat dirs;
        for (int i = 0; i < 3; ++i) {
            const auto t0 = std::chrono::steady_clock::now();
            dirs = orientationField(intensity, p, fill);
            best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        }
        std::printf("orientation %s at 640x480: %.2f ms (near-zero pixels %d)\n",
                    fill == GradientFill::ThinPlate ? "thin-plate" : "pull-push", best,
                    cv::countNonZero(nearZeroGradientMask(orientationGradient(intensity, p), p.nearZeroGradient)));
        // Every pixel gets a unit direction.
        for (int y = 0; y < dirs.rows; y += 7)
            for (int x = 0; x < dirs.cols; x += 7) {
                const cv::Vec2f d = dirs.at<cv::Vec2f>(y, x);
                EXPECT_NEAR(d[0] * d[0] + d[1] * d[1], 1.f, 1e-3f);
            }
    }
}

TEST(ImpressionistOrientation, RunningHeadingBlendsSmallTurnsAndTakesLargeOnes) {
    const auto field = [](float angle) { return cv::Mat(8, 8, CV_32FC2, cv::Scalar(std::cos(angle), std::sin(angle))); };
    ImpressionistParams p;
    ImpressionistStroke s;
    s.centre = {4.f, 4.f};
    std::vector<ImpressionistStroke> strokes{s};
    const float deg = float(M_PI / 180.0);
    const Following following{30.f * deg, 0.5f};
    orientStrokes(strokes, field(0.f), p, following);
    EXPECT_NEAR(strokes[0].angle, 0.f, 1e-5f);
    orientStrokes(strokes, field(10.f * deg), p, following);  // a small turn: about half of it
    EXPECT_NEAR(strokes[0].angle / deg, 5.f, 0.1f);
    orientStrokes(strokes, field(80.f * deg), p, following);  // a large one: all of it
    EXPECT_NEAR(strokes[0].angle / deg, 80.f, 1e-3f);
    // Axial: a field turned by 180 degrees is the same stroke, no turn at all.
    orientStrokes(strokes, field(260.f * deg), p, following);
    EXPECT_NEAR(std::remainder(strokes[0].angle / deg - 80.f, 180.f), 0.f, 1e-3f);
}
