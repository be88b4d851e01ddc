// The tracker's Harris response made on the GPU (frame/gpu_harris.hpp) against the CPU's: the grey
// frame is cv::cvtColor's, the response is harrisResponse's bit for bit, the corners chosen from it are
// the same, and a curly clip painted with the corners from either side is the same painting.
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "frame/frame_input.hpp"
#include "frame/frame_painter.hpp"
#include "frame/gpu_harris.hpp"
#include "gpu/shader_constants.h"
#include "gpu/timestamps.hpp"
#include "support/field_run.hpp"
#include "support/gpu_test.hpp"
#include "support/known_motion.hpp"
#include "track/corners.hpp"
#include "track/feature_tracker.hpp"

namespace impasto {
namespace {

using testing::GpuTest;

cv::Mat greyOf(const cv::Mat& rgb) {
    cv::Mat grey;
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
    return grey;
}

// Pixels whose float bits differ (so -0 and 0 differ, and NaN equals only its own bits).
int differingBits(const cv::Mat& a, const cv::Mat& b) {
    int n = 0;
    for (int y = 0; y < a.rows; ++y)
        for (int x = 0; x < a.cols; ++x) n += std::memcmp(a.ptr<float>(y) + x, b.ptr<float>(y) + x, sizeof(float)) != 0;
    return n;
}

TEST(HarrisGrey, TheFixedPointFormulaIsCvtColorsForEveryColour) {
    // Every 24-bit colour once: 4096 x 4096 pixels.
    cv::Mat rgb(4096, 4096, CV_8UC3);
    for (int y = 0; y < rgb.rows; ++y)
        for (int x = 0; x < rgb.cols; ++x) {
            const uint32_t c = uint32_t(y) * 4096u + uint32_t(x);
            rgb.at<cv::Vec3b>(y, x) = {uint8_t(c), uint8_t(c >> 8), uint8_t(c >> 16)};
        }
    const cv::Mat grey = greyOf(rgb);
    int wrong = 0;
    for (int y = 0; y < rgb.rows; ++y)
        for (int x = 0; x < rgb.cols; ++x) {
            const cv::Vec3b p = rgb.at<cv::Vec3b>(y, x);
            const int expected =
                (p[0] * kGreyR + p[1] * kGreyG + p[2] * kGreyB + (1 << (kGreyShift - 1))) >> kGreyShift;
            wrong += grey.at<uint8_t>(y, x) != expected;
        }
    EXPECT_EQ(wrong, 0);
}

TEST(HarrisCorners, TrackerWithGivenCornersMatchesTheDetectingOne) {
    // The corners selected from the response after tracking (CornerSource::Given) are the ones
    // detection takes, subpixel refinement included: the same matches every frame.
    const auto clip = testing::makeKnownMotionClip(testing::photoPath("fruits.jpg"), {320, 240}, 4);
    TrackerParams params;
    FeatureTracker detecting(params), given(params, CornerSource::Given);
    CornerBuffers buffers;
    for (const cv::Mat& rgb : clip.frames) {
        const cv::Mat grey = greyOf(rgb);
        const FeatureMatches a = detecting.track(grey);
        FeatureMatches b = given.track(grey);
        EXPECT_EQ(b.currentCorners, 0);
        b.currentCorners = given.setCorners(harrisResponse(grey, buffers));
        EXPECT_EQ(a.currentCorners, b.currentCorners);
        EXPECT_EQ(a.previousCorners, b.previousCorners);
        EXPECT_EQ(a.previous, b.previous);
        EXPECT_EQ(a.current, b.current);
    }
    EXPECT_THROW(given.setCorners(harrisResponse(greyOf(clip.frames[0]), buffers)), Error);
    EXPECT_THROW(FeatureTracker(TrackerParams{TrackerKind::Sift}, CornerSource::Given), Error);
}

struct GpuSide {
    cv::Mat grey, response;
};

GpuSide runGpu(gpu::Context& ctx, const cv::Mat& rgb) {
    FrameInput input(ctx, uint32_t(rgb.cols), uint32_t(rgb.rows), 1);
    GpuHarris harris(ctx, input.buffer(), uint32_t(rgb.cols), uint32_t(rgb.rows), 1, true);
    gpu::GpuTimer timer(ctx, 8);
    testing::runField(ctx, input, harris, rgb, timer);
    return {harris.grey(), harris.response().clone()};
}

// The GPU's grey and response against the CPU's on one frame, and the corners chosen from each.
void expectTheCpusBits(gpu::Context& ctx, const cv::Mat& rgb) {
    SCOPED_TRACE(std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows));
    const GpuSide gpu = runGpu(ctx, rgb);
    const cv::Mat grey = greyOf(rgb);
    ASSERT_EQ(gpu.grey.size(), grey.size());
    EXPECT_EQ(cv::countNonZero(gpu.grey != grey), 0);
    CornerBuffers buffers;
    const cv::Mat& cpu = harrisResponse(grey, buffers);
    EXPECT_EQ(differingBits(gpu.response, cpu), 0);
    const Corners detected = detectHarrisCorners(grey, CornerParams{});
    const Corners selected = selectHarrisCorners(grey, gpu.response, CornerParams{});
    EXPECT_EQ(detected.points, selected.points);
    EXPECT_EQ(detected.strength, selected.strength);
}

class GpuHarrisOnPhoto : public GpuTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(GpuHarrisOnPhoto, GreyAndResponseAreTheCpusBits) {
    const cv::Mat photo = testing::loadPhoto(GetParam());
    expectTheCpusBits(ctx(), photo);
    // Odd sizes: tiles cut by the right and bottom sides, and frames no wider than the border.
    for (const cv::Size size : {cv::Size(641, 479), cv::Size(97, 61), cv::Size(21, 5), cv::Size(5, 5), cv::Size(3, 2)}) {
        cv::Mat resized;
        cv::resize(photo, resized, size, 0, 0, cv::INTER_AREA);
        expectTheCpusBits(ctx(), resized);
    }
}

INSTANTIATE_TEST_SUITE_P(OpencvDoc, GpuHarrisOnPhoto, ::testing::Values("fruits.jpg", "baboon.jpg", "building.jpg"),
                         testing::photoName);

TEST_F(GpuTest, GpuHarrisGivesTheCpusBitsAtFullContrast) {
    // Derivatives and window sums at their extremes: noise of every channel's full range, and a
    // black and white checkerboard of single pixels (|Sobel| up to 1020).
    cv::Mat noise(67, 131, CV_8UC3), board(40, 40, CV_8UC3);
    cv::randu(noise, 0, 256);
    for (int y = 0; y < board.rows; ++y)
        for (int x = 0; x < board.cols; ++x) board.at<cv::Vec3b>(y, x) = cv::Vec3b::all((x + y) % 2 ? 255 : 0);
    expectTheCpusBits(ctx(), noise);
    expectTheCpusBits(ctx(), board);
}

std::vector<FrameResult> paintClip(gpu::Context& ctx, const std::vector<cv::Mat>& frames, ComputeSide side) {
    PaintParams params;
    params.tracker.harrisOn = side;
    FramePainter painter(ctx, uint32_t(frames[0].cols), uint32_t(frames[0].rows), params);
    std::vector<FrameResult> results;
    for (const cv::Mat& f : frames) results.push_back(painter.paint(f));
    return results;
}

TEST_F(GpuTest, ACurlyClipWithTheGpusCornersIsTheCpusPainting) {
    const std::vector<cv::Mat> frames = testing::readClip(testing::photoPath("vtest.avi"), 6, {320, 240});
    ASSERT_EQ(frames.size(), 6u);
    const std::vector<FrameResult> cpu = paintClip(ctx(), frames, ComputeSide::Cpu);
    const std::vector<FrameResult> gpu = paintClip(ctx(), frames, ComputeSide::Gpu);
    int tracked = 0;
    for (size_t i = 0; i < frames.size(); ++i) {
        SCOPED_TRACE("frame " + std::to_string(i));
        EXPECT_GT(cpu[i].featureMatches.currentCorners, 0);
        EXPECT_EQ(cpu[i].featureMatches.currentCorners, gpu[i].featureMatches.currentCorners);
        EXPECT_EQ(cpu[i].featureMatches.current, gpu[i].featureMatches.current);
        EXPECT_EQ(cpu[i].event, gpu[i].event);
        tracked += cpu[i].event == FrameEvent::Tracked;
        ASSERT_EQ(cpu[i].strokes.size(), gpu[i].strokes.size());
        for (size_t s = 0; s < cpu[i].strokes.size(); ++s)
            EXPECT_EQ(cpu[i].strokes[s].controlPoints, gpu[i].strokes[s].controlPoints);
        EXPECT_EQ(cv::norm(cpu[i].painting, gpu[i].painting, cv::NORM_INF), 0.0);
        // The GPU side's pass is timed with the analysis.
        EXPECT_EQ(cpu[i].passesMs.count("harris_response"), 0u);
        EXPECT_EQ(gpu[i].passesMs.count("harris_response"), 1u);
    }
    EXPECT_GE(tracked, 3);
}

}  // namespace
}  // namespace impasto
