// Litwinowicz 1997 §3.B: strokes normal to the gradient, near-zero gradients filled from around them.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/params.hpp"
#include "field/host_tensor_field.hpp"
#include "strokes/impressionist_clipping.hpp"
#include "strokes/impressionist_orientation.hpp"
#include "support/gpu_test.hpp"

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
    setAngleJitter(s[0], 0.1f);
    orientStrokes(s, cv::Mat(), p);
    EXPECT_NEAR(strokeAngle(s[0]), float(M_PI / 4) + 0.1f, 1e-6f);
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
    EXPECT_NEAR(strokeAngle(strokes[0]), 0.f, 1e-5f);
    orientStrokes(strokes, field(10.f * deg), p, following);  // a small turn: about half of it
    EXPECT_NEAR(strokeAngle(strokes[0]) / deg, 5.f, 0.1f);
    orientStrokes(strokes, field(80.f * deg), p, following);  // a large one: all of it
    EXPECT_NEAR(strokeAngle(strokes[0]) / deg, 80.f, 1e-3f);
    // Axial: a field turned by 180 degrees is the same stroke, no turn at all.
    orientStrokes(strokes, field(260.f * deg), p, following);
    EXPECT_NEAR(std::remainder(strokeAngle(strokes[0]) / deg - 80.f, 180.f), 0.f, 1e-3f);
}

namespace {

// The orientation field of the impressionist style as its stages build it: the pull-push pyramid of
// the wider blur's gradients (HostTensorField, the GPU passes' host side), at 2 px regions.
TensorPyramid orientationPyramid(const cv::Mat& rgb) {
    FieldParams f;
    ImpressionistParams p;
    f.blurSigma = orientationBlurSigma(p);
    f.edgeThreshold = p.nearZeroGradient / 255.f;
    f.edgeHysteresis = p.nearZeroHysteresis;
    f.regionPx = 2;
    HostTensorField field(uint32_t(rgb.cols), uint32_t(rgb.rows), f, FieldOutputs::Pyramid);
    field.compute(fieldLuminance(rgb));
    return field.pyramid();
}

// The per-pixel direction image of the pyramid (each pixel centre's stroke direction), which
// orientStrokes(directions) samples bilinearly in doubled-angle form.
cv::Mat directionImage(const TensorPyramid& pyramid) {
    cv::Mat directions(pyramid.imageHeight, pyramid.imageWidth, CV_32FC2);
    for (int y = 0; y < directions.rows; ++y)
        for (int x = 0; x < directions.cols; ++x) {
            const glm::vec2 d = pyramid.strokeDirection(0, {float(x) + 0.5f, float(y) + 0.5f});
            directions.at<cv::Vec2f>(y, x) = {d.x, d.y};
        }
    return directions;
}

}  // namespace

TEST(ImpressionistOrientation, PyramidSampledAtTheCentresIsThePixelFieldSampledThere) {
    // At pixel centres both read the same tensor. Between them the pyramid interpolates the tensors and
    // the image the unit directions made of them; those differ where the direction turns within a pixel
    // or two, at junctions where the tensors nearly cancel. On this photo: median ~0.23 degrees, 99% within
    // ~7 (the strokes' own perturbation dAngle is up to 15).
    ImpressionistParams p;
    const cv::Mat rgb = impasto::testing::loadPhoto("fruits.jpg", {320, 240});
    const TensorPyramid pyramid = orientationPyramid(rgb);
    const cv::Mat directions = directionImage(pyramid);
    cv::RNG rng(3);
    std::vector<ImpressionistStroke> onCentres, between;
    for (int i = 0; i < 4000; ++i) {
        ImpressionistStroke s;
        setAngleJitter(s, rng.uniform(-0.2f, 0.2f));
        s.centre = {float(rng.uniform(0, rgb.cols)) + 0.5f, float(rng.uniform(0, rgb.rows)) + 0.5f};
        onCentres.push_back(s);
        s.centre = {rng.uniform(0.f, float(rgb.cols)), rng.uniform(0.f, float(rgb.rows))};
        between.push_back(s);
    }
    for (std::vector<ImpressionistStroke>* strokes : {&onCentres, &between}) {
        std::vector<ImpressionistStroke> fromImage = *strokes, fromPyramid = *strokes;
        orientStrokes(fromImage, directions, p);
        orientStrokes(fromPyramid, pyramid, p);
        std::vector<float> diff;
        for (size_t i = 0; i < fromImage.size(); ++i) diff.push_back(axialDiffDeg(strokeAngle(fromImage[i]), strokeAngle(fromPyramid[i])));
        std::sort(diff.begin(), diff.end());
        const float median = diff[diff.size() / 2], p99 = diff[diff.size() * 99 / 100];
        if (strokes == &onCentres) {
            EXPECT_LT(diff.back(), 0.01f) << "at pixel centres the same tensor";
        } else {
            std::printf("orientation between pixel centres, degrees: median %.4f, 99th percentile %.3f, max %.2f\n",
                        median, p99, diff.back());
            EXPECT_LT(median, 0.3f);
            EXPECT_LT(p99, 10.f);
        }
    }
}

TEST(ImpressionistOrientation, PyramidGivesTheStrokeAlongTheEdge) {
    // Stripes at 30 degrees: strokes run along them, at the dAngle asked for on top.
    const cv::Mat rgb = stripesAroundAFlatBand(160, 120, 30.f, 0.f);
    const TensorPyramid pyramid = orientationPyramid(rgb);
    ImpressionistParams p;
    std::vector<ImpressionistStroke> strokes(3);
    strokes[0].centre = {40.3f, 50.7f};
    strokes[1].centre = {80.f, 60.f};
    strokes[2].centre = {101.9f, 33.2f};
    setAngleJitter(strokes[2], 0.1f);
    orientStrokes(strokes, pyramid, p);
    const float deg = float(M_PI / 180.0);
    EXPECT_LT(axialDiffDeg(strokeAngle(strokes[0]), 30.f * deg), 2.f);
    EXPECT_LT(axialDiffDeg(strokeAngle(strokes[1]), 30.f * deg), 2.f);
    EXPECT_LT(axialDiffDeg(strokeAngle(strokes[2]), 30.f * deg + 0.1f), 2.f);
}
