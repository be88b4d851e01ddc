// The curly tracer's reference images made on the GPU (frame/gpu_reference_images.hpp) against
// makeReferences' OpenCV blurs, and a still painted with them against one painted with the CPU's.
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "base/params.hpp"
#include "eval/image_metrics.hpp"
#include "frame/frame_input.hpp"
#include "frame/frame_painter.hpp"
#include "frame/gpu_reference_images.hpp"
#include "gpu/commands.hpp"
#include "gpu/timestamps.hpp"
#include "strokes/reference_image.hpp"
#include "support/field_run.hpp"
#include "support/gpu_test.hpp"

namespace impasto {
namespace {

using testing::GpuTest;

// The default layers' sigmas (two at half resolution, one at full), no blur, and a wide one.
const std::vector<float> kSigmas = {5.f, 2.5f, 1.2f, 0.f, 8.f};

std::vector<ReferenceImage> gpuReferences(gpu::Context& ctx, const cv::Mat& rgb, const std::vector<float>& sigmas) {
    const uint32_t w = uint32_t(rgb.cols), h = uint32_t(rgb.rows);
    FrameInput input(ctx, w, h, 1);
    GpuReferenceImages references(ctx, input.buffer(), w, h, sigmas);
    gpu::GpuTimer timer(ctx, 8);
    testing::runField(ctx, input, references, rgb, timer);
    return references.references();
}

struct Difference {
    double max = 0, mean = 0;
};

Difference difference(const cv::Mat& gpuRgba, const cv::Mat& cpuRgb) {
    cv::Mat rgb, diff;
    cv::cvtColor(gpuRgba, rgb, cv::COLOR_RGBA2RGB);
    cv::absdiff(rgb, cpuRgb, diff);
    double max = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &max);
    return {max, cv::mean(diff.reshape(1))[0]};
}

cv::Mat noise(cv::Size size) {
    cv::Mat rgb(size, CV_8UC3);
    cv::setRNGSeed(7);
    cv::randu(rgb, cv::Scalar::all(0), cv::Scalar::all(256));
    return rgb;
}

// Each layer's image is makeReferences' to the level where both sides of the frame are even (or
// the frame is too small to be halved): the blur is OpenCV's fixed point, done the same, and so is
// the 2x2 halving. Where a halved side is odd, OpenCV's area weights are summed in another order in
// floats: there the wide layers may differ by a level, 0.1 on average at most.
void expectMatchesMakeReferences(gpu::Context& ctx, const cv::Mat& rgb, const std::string& what) {
    ReferenceBuffers buffers;
    const std::vector<ReferenceImage> cpu = makeReferences(rgb, kSigmas, buffers);
    const std::vector<ReferenceImage> gpu = gpuReferences(ctx, rgb, kSigmas);
    ASSERT_EQ(gpu.size(), cpu.size());
    const bool even = rgb.cols % 2 == 0 && rgb.rows % 2 == 0;
    for (size_t i = 0; i < cpu.size(); ++i) {
        SCOPED_TRACE(what + ", sigma " + std::to_string(kSigmas[i]));
        ASSERT_EQ(gpu[i].rgb.type(), CV_8UC4);
        ASSERT_EQ(gpu[i].rgb.size(), cpu[i].rgb.size());
        EXPECT_EQ(gpu[i].width, cpu[i].width);
        EXPECT_EQ(gpu[i].height, cpu[i].height);
        EXPECT_EQ(gpu[i].scale, cpu[i].scale);
        const Difference d = difference(gpu[i].rgb, cpu[i].rgb);
        const bool halved = cpu[i].rgb.cols != rgb.cols;
        if (even || !halved) {
            EXPECT_EQ(d.max, 0.0) << "mean " << d.mean;
        } else {
            EXPECT_LE(d.max, 1.0);
            EXPECT_LE(d.mean, 0.1);
        }
        std::printf("%s sigma %.1f: max %.0f mean %.4f\n", what.c_str(), double(kSigmas[i]), d.max, d.mean);
    }
}

class ReferenceImagesOnPhoto : public GpuTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(ReferenceImagesOnPhoto, GpuMakesTheLevelsOfMakeReferences) {
    for (cv::Size size : {cv::Size(640, 480), cv::Size(333, 251), cv::Size(320, 241), cv::Size(241, 320)}) {
        const cv::Mat rgb = testing::loadPhoto(GetParam(), size);
        expectMatchesMakeReferences(ctx(), rgb, std::string(GetParam()) + " " + std::to_string(size.width) + "x" +
                                                    std::to_string(size.height));
    }
}

INSTANTIATE_TEST_SUITE_P(RealPhotos, ReferenceImagesOnPhoto, ::testing::Values("fruits.jpg", "baboon.jpg"),
                         testing::photoName);

TEST_F(GpuTest, ReferenceImagesOfNoiseAndSmallFrames) {
    // Noise: every tap of every window matters; small frames: no halving, and windows wider than the
    // frame, which reflect again and again.
    for (cv::Size size : {cv::Size(257, 130), cv::Size(12, 9), cv::Size(15, 40), cv::Size(1, 7), cv::Size(5, 1)})
        expectMatchesMakeReferences(ctx(), noise(size),
                                    "noise " + std::to_string(size.width) + "x" + std::to_string(size.height));
}

// Frames in flight: each slot reads back its own frame's references.
TEST_F(GpuTest, ReferenceImagesOfEachSlotAreItsFrames) {
    const cv::Size size(160, 120);
    const std::vector<cv::Mat> frames = {testing::loadPhoto("fruits.jpg", size), testing::loadPhoto("baboon.jpg", size)};
    FrameInput input(ctx(), uint32_t(size.width), uint32_t(size.height), 1);
    GpuReferenceImages references(ctx(), input.buffer(), uint32_t(size.width), uint32_t(size.height), kSigmas, 2);
    gpu::GpuTimer timer(ctx(), 8);
    gpu::CommandRecorder rec(ctx());
    for (uint32_t slot = 0; slot < 2; ++slot) {
        input.upload(frames[slot]);
        VkCommandBuffer cmd = rec.begin();
        timer.reset(cmd);
        input.recordUpload(cmd, timer);
        references.record(cmd, timer, slot);
        rec.submitAndWait("reference images slot test");
    }
    for (uint32_t slot = 0; slot < 2; ++slot) {
        ReferenceBuffers buffers;
        const std::vector<ReferenceImage> cpu = makeReferences(frames[slot], kSigmas, buffers);
        const std::vector<ReferenceImage> gpu = references.references(slot);
        for (size_t i = 0; i < cpu.size(); ++i)
            EXPECT_EQ(difference(gpu[i].rgb, cpu[i].rgb).max, 0.0) << "slot " << slot << ", sigma " << kSigmas[i];
    }
}

TEST(ReferenceKernel, WholeWeightsThatSumTo256) {
    for (double sigma : {0.6, 1.146, 1.2, 2.449, 5.0, 12.0}) {
        const std::vector<uint32_t> k = gaussianKernel256(sigma);
        EXPECT_EQ(k.size(), size_t(std::lrint(sigma * 6.0 + 1.0) | 1));
        uint32_t sum = 0;
        for (uint32_t w : k) sum += w;
        EXPECT_EQ(sum, 256u) << sigma;
        // Symmetric, and rising to the centre but for the carried rounding errors: a tap may sit a
        // 256th above its inner neighbour (the centre, which takes what is left, too).
        for (size_t i = 0; i < k.size() / 2; ++i) {
            EXPECT_EQ(k[i], k[k.size() - 1 - i]);
            EXPECT_LE(k[i], k[i + 1] + 1);
        }
    }
    EXPECT_EQ(gaussianKernel256(0.0), std::vector<uint32_t>{256});
}

std::vector<cv::Mat> paintClip(gpu::Context& ctx, const std::vector<cv::Mat>& frames, ComputeSide references) {
    PaintParams p = defaultParams();
    p.curly.referencesOn = references;
    FramePainter painter(ctx, uint32_t(frames[0].cols), uint32_t(frames[0].rows), p);
    std::vector<cv::Mat> paintings;
    for (const cv::Mat& f : frames) paintings.push_back(painter.paint(f).painting);
    return paintings;
}

FrameResult paint(gpu::Context& ctx, const cv::Mat& rgb, ComputeSide references,
                  FrameDepth depth = FrameDepth::Eight) {
    PaintParams p = defaultParams();
    p.curly.referencesOn = references;
    FramePainter painter(ctx, uint32_t(rgb.cols), uint32_t(rgb.rows), p, 0, depth);
    if (depth == FrameDepth::Eight) return painter.paint(rgb);
    cv::Mat wide;
    rgb.convertTo(wide, CV_32FC3);
    return painter.paint(wide);
}

// The same references make the same strokes: with even sides, the same bytes. With an odd side the
// wide layers' references may differ by a level here and there, which moves a stroke's stop where
// its colour difference sits at the threshold: the paintings differ in few pixels (under 2%), and
// by little on average (under 0.5 levels).
TEST_F(GpuTest, ReferenceImagesFromTheGpuPaintTheStill) {
    const cv::Mat even = testing::loadPhoto("fruits.jpg", {640, 480});
    const FrameResult cpu = paint(ctx(), even, ComputeSide::Cpu);
    const FrameResult gpu = paint(ctx(), even, ComputeSide::Gpu);
    EXPECT_TRUE(gpu.passesMs.count("reference_images"));
    EXPECT_FALSE(cpu.passesMs.count("reference_images"));
    ASSERT_EQ(gpu.painting.size(), cpu.painting.size());
    EXPECT_EQ(cv::norm(gpu.painting, cpu.painting, cv::NORM_INF), 0.0);
    EXPECT_EQ(gpu.strokes.size(), cpu.strokes.size());
    std::printf("640x480 on %s: reference passes %.2f + %.2f ms; tracing %.2f (CPU references) and %.2f ms\n",
                ctx().properties().deviceName, gpu.passesMs.at("reference_images"),
                gpu.passesMs.at("readback_references"), cpu.stagesMs.at(Stage::Tracing),
                gpu.stagesMs.at(Stage::Tracing));
    std::printf("640x480 on %s: reference passes %.2f + %.2f ms; tracing %.2f (CPU references) and %.2f ms\n",
                ctx().properties().deviceName, gpu.passesMs.at("reference_images"),
                gpu.passesMs.at("readback_references"), cpu.stagesMs.at(Stage::Tracing),
                gpu.stagesMs.at(Stage::Tracing));

    const cv::Mat odd = testing::loadPhoto("baboon.jpg", {481, 361});
    const FrameResult oddCpu = paint(ctx(), odd, ComputeSide::Cpu);
    const FrameResult oddGpu = paint(ctx(), odd, ComputeSide::Gpu);
    cv::Mat diff, differing;
    cv::absdiff(oddGpu.painting, oddCpu.painting, diff);
    cv::cvtColor(diff, differing, cv::COLOR_RGBA2GRAY);
    const double share = double(cv::countNonZero(differing)) / double(differing.total());
    const double mad = meanAbsoluteDifference(oddGpu.painting, oddCpu.painting);
    EXPECT_LT(share, 0.02);
    EXPECT_LT(mad, 0.5);
    std::printf("481x361: %.3f%% of the pixels differ, by %.3f levels on average\n", 100.0 * share, mad);
}

// Carried strokes are re-traced on the GPU's references as well: a clip's frames are the same bytes.
TEST_F(GpuTest, ReferenceImagesFromTheGpuPaintTheClip) {
    const std::vector<cv::Mat> frames = testing::readClip(testing::photoPath("vtest.avi"), 4, {320, 240});
    ASSERT_EQ(frames.size(), 4u);
    const std::vector<cv::Mat> cpu = paintClip(ctx(), frames, ComputeSide::Cpu);
    const std::vector<cv::Mat> gpu = paintClip(ctx(), frames, ComputeSide::Gpu);
    for (size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(cv::norm(gpu[i], cpu[i], cv::NORM_INF), 0.0) << "frame " << i;
}

// Colours of more than 8 bits keep the CPU's float blurs, whatever the option says.
TEST_F(GpuTest, WideColoursKeepTheCpuReferences) {
    const cv::Mat rgb = testing::loadPhoto("fruits.jpg", {160, 120});
    const FrameResult cpu = paint(ctx(), rgb, ComputeSide::Cpu, FrameDepth::Wide);
    const FrameResult gpu = paint(ctx(), rgb, ComputeSide::Gpu, FrameDepth::Wide);
    EXPECT_FALSE(gpu.passesMs.count("reference_images"));
    EXPECT_EQ(cv::norm(gpu.painting, cpu.painting, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace impasto
