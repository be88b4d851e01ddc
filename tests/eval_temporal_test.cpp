// The temporal warping error (Lai et al. 2018) on clips whose truth is known: zero for a perfectly steady
// output, clearly positive for per-frame noise, equal to the input's floor for the input itself, and a mask
// that drops what moves out of the frame.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "base/error.hpp"
#include "eval/temporal_error.hpp"
#include "io/image_io.hpp"
#include "io/video_io.hpp"
#include "support/known_motion.hpp"

using namespace impasto;
namespace fs = std::filesystem;

namespace {

const std::string kData = "/usr/share/doc/opencv-doc/examples/data/";

const impasto::testing::KnownMotionClip& movingClip() {
    static const impasto::testing::KnownMotionClip clip = impasto::testing::makeKnownMotionClip(kData + "fruits.jpg", {320, 240}, 8);
    return clip;
}

}  // namespace

TEST(TemporalError, IdenticalFramesGiveZero) {
    const cv::Mat still = readImageRgb8(kData + "baboon.jpg");
    const std::vector<cv::Mat> clip(5, still);
    const TemporalError r = temporalWarpingError(clip, clip);
    EXPECT_EQ(r.frames, 5);
    ASSERT_EQ(r.perFrame.size(), 4u);
    EXPECT_NEAR(r.error, 0.0, 1e-6);
    EXPECT_NEAR(r.inputFloor, 0.0, 1e-6);
    EXPECT_GT(r.validShare, 0.99);
}

TEST(TemporalError, PerFrameNoiseOnAStillIsClearlyPositive) {
    const cv::Mat still = readImageRgb8(kData + "baboon.jpg");
    const std::vector<cv::Mat> input(5, still);
    const std::vector<cv::Mat> noisy = impasto::testing::stillWithNoise(still, 5, 10.0);
    const TemporalError r = temporalWarpingError(input, noisy);
    // Two independent N(0, 10/255) per channel: E[|d|^2] = 3 * 2 * (10/255)^2 ~ 0.0092 before clamping.
    EXPECT_GT(r.error, 0.006);
    EXPECT_LT(r.error, 0.012);
    EXPECT_NEAR(r.inputFloor, 0.0, 1e-6);
}

TEST(TemporalError, TheInputComparedWithItselfEqualsItsFloorWhichIsSmall) {
    const auto& clip = movingClip();
    const TemporalError r = temporalWarpingError(clip.frames, clip.frames);
    EXPECT_DOUBLE_EQ(r.error, r.inputFloor);
    EXPECT_GT(r.inputFloor, 0.0);
    // The flow explains the camera's motion: what is left is interpolation and flow error, far below what a
    // frame-to-frame change without warping would cost.
    double unwarped = 0;
    for (size_t t = 1; t < clip.frames.size(); ++t) {
        cv::Mat a, b;
        clip.frames[t].convertTo(a, CV_32FC3, 1 / 255.0);
        clip.frames[t - 1].convertTo(b, CV_32FC3, 1 / 255.0);
        const cv::Mat d = a - b;
        unwarped += cv::sum(d.mul(d))[0] + cv::sum(d.mul(d))[1] + cv::sum(d.mul(d))[2];
    }
    unwarped /= double(clip.frames.size() - 1) * 320 * 240;
    EXPECT_LT(r.inputFloor, 0.003);
    EXPECT_LT(r.inputFloor, unwarped / 5) << "unwarped " << unwarped;
}

TEST(TemporalError, AnOutputThatMovesWithTheInputScoresNearTheFloorAndNoiseScoresHigher) {
    const auto& clip = movingClip();
    // A "painting" that is a fixed colour transform of the input moves exactly with it.
    std::vector<cv::Mat> steady, flickering;
    for (size_t t = 0; t < clip.frames.size(); ++t) {
        steady.push_back(cv::Scalar::all(255) - clip.frames[t]);
        flickering.push_back(impasto::testing::addSensorNoise(steady.back(), 8.0, 100 + t));
    }
    const TemporalError s = temporalWarpingError(clip.frames, steady);
    const TemporalError f = temporalWarpingError(clip.frames, flickering);
    EXPECT_NEAR(s.error, s.inputFloor, 0.2 * s.inputFloor + 1e-5);
    EXPECT_GT(f.error, s.error + 0.003);
}

TEST(TemporalError, MaskDropsTargetsOutsideTheFrameAndInconsistentFlow) {
    const cv::Size size(40, 30);
    // Everything moves 5 px to the right between t-1 and t: flow t -> t-1 points 5 px left.
    cv::Mat forward(size, CV_32FC2, cv::Scalar(-5, 0)), backward(size, CV_32FC2, cv::Scalar(5, 0));
    cv::Mat mask = consistentFlowMask(forward, backward);
    EXPECT_EQ(cv::countNonZero(mask.colRange(0, 5)), 0);  // their source left the frame
    EXPECT_EQ(cv::countNonZero(mask.colRange(5, 40)), 35 * 30);

    // A backward flow that disagrees (an occlusion) is masked too.
    cv::Mat wrong(size, CV_32FC2, cv::Scalar(-5, 0));
    mask = consistentFlowMask(forward, wrong);
    EXPECT_EQ(cv::countNonZero(mask), 0);

    // A pure pan of a real photo: the strip that came into view is masked, most of the rest is kept.
    const cv::Mat photo = readImageRgb8(kData + "fruits.jpg");
    std::vector<cv::Mat> pan;
    for (int t = 0; t < 3; ++t) pan.push_back(photo(cv::Rect(100 + 6 * t, 100, 200, 150)).clone());
    const TemporalError r = temporalWarpingError(pan, pan);
    EXPECT_LT(r.validShare, 1.0 - 5.0 / 200.0);
    EXPECT_GT(r.validShare, 0.85);
}

TEST(TemporalError, SizesMustAgree) {
    const cv::Mat a(30, 40, CV_8UC3, cv::Scalar::all(1)), b(30, 41, CV_8UC3, cv::Scalar::all(1));
    EXPECT_THROW(temporalWarpingError({a, a}, {a, b}), Error);
    EXPECT_THROW(temporalWarpingError({a, b}, {a, b}), Error);
    EXPECT_THROW(temporalWarpingError({a, a}, {a}), Error);
}

TEST(TemporalError, StreamingFromSourcesMatchesTheListsAndHonoursTheLimit) {
    const auto& clip = movingClip();
    const auto dir = fs::temp_directory_path() / ("impasto-temporal-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    impasto::testing::writeClip(clip.frames, (dir / "in_%03d.png").string(), 25);
    auto a = FrameSource::open((dir / "in_%03d.png").string());
    auto b = FrameSource::open((dir / "in_%03d.png").string());
    const TemporalError streamed = temporalWarpingError(*a, *b, 5);
    fs::remove_all(dir);
    const std::vector<cv::Mat> first5(clip.frames.begin(), clip.frames.begin() + 5);
    const TemporalError listed = temporalWarpingError(first5, first5);
    EXPECT_EQ(streamed.frames, 5);
    EXPECT_DOUBLE_EQ(streamed.error, listed.error);
}

TEST(TemporalError, SpeedAt640x480IsReported) {
    const auto clip = impasto::testing::makeKnownMotionClip(kData + "fruits.jpg", {640, 480}, 5);
    TemporalErrorMeter meter;
    // The first pair pays for DIS's buffers and OpenCV's thread pool: not what a long clip costs per frame.
    meter.add(clip.frames[0], clip.frames[0]);
    meter.add(clip.frames[1], clip.frames[1]);
    const auto start = std::chrono::steady_clock::now();
    for (size_t t = 2; t < clip.frames.size(); ++t) meter.add(clip.frames[t], clip.frames[t]);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() / 3;
    RecordProperty("ms_per_frame_pair", std::to_string(ms));
    std::printf("temporal warping error at 640x480: %.1f ms per frame pair\n", ms);
    EXPECT_LT(ms, 2000.0);
}

TEST(KnownMotion, ToNextCarriesEachFrameOntoTheNext) {
    const auto& clip = movingClip();
    ASSERT_EQ(clip.toNext.size(), clip.frames.size() - 1);
    for (size_t t = 0; t + 1 < clip.frames.size(); ++t) {
        // Frame t+1 pulled back into frame t's pixels along the true motion looks like frame t.
        cv::Mat back;
        cv::warpPerspective(clip.frames[t + 1], back, clip.toNext[t], clip.frames[t].size(),
                            cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
        const cv::Rect inner(20, 20, 280, 200);  // away from what enters or leaves the view
        cv::Mat d;
        cv::absdiff(back(inner), clip.frames[t](inner), d);
        EXPECT_LT(cv::mean(d)[0] + cv::mean(d)[1] + cv::mean(d)[2], 3 * 4.0) << "frame " << t;
        // The motion is what the default path promises: a few pixels, not a jump.
        const cv::Point2d c = impasto::testing::applyHomography(clip.toNext[t], {160, 120});
        EXPECT_GT(cv::norm(c - cv::Point2d(160, 120)), 1.0);
        EXPECT_LT(cv::norm(c - cv::Point2d(160, 120)), 8.0);
    }
}

TEST(KnownMotion, NoiseIsDeterministicAndHasTheAskedSpread) {
    const cv::Mat grey(100, 100, CV_8UC3, cv::Scalar::all(128));
    const cv::Mat a = impasto::testing::addSensorNoise(grey, 5.0, 7), b = impasto::testing::addSensorNoise(grey, 5.0, 7);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
    cv::Scalar mean, stddev;
    cv::meanStdDev(a.reshape(1), mean, stddev);
    EXPECT_NEAR(mean[0], 128.0, 0.3);
    EXPECT_NEAR(stddev[0], 5.0, 0.3);
    EXPECT_GT(cv::norm(a, impasto::testing::addSensorNoise(grey, 5.0, 8), cv::NORM_L1), 0.0);
}
