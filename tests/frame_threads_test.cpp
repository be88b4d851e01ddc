// A painter's CPU stages run on a pool of its own: the paintings are the same bytes on any number of
// threads.
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "config/config.hpp"
#include "eval/known_motion.hpp"
#include "frame/frame_painter.hpp"
#include "support/gpu_test.hpp"
#include "support/known_motion.hpp"

namespace impasto {
namespace {

using testing::GpuTest;

std::vector<cv::Mat> paintClip(gpu::Context& ctx, const std::vector<cv::Mat>& frames, const PaintParams& p,
                               size_t threads) {
    FramePainter painter(ctx, uint32_t(frames[0].cols), uint32_t(frames[0].rows), p, threads);
    std::vector<cv::Mat> out;
    for (const cv::Mat& f : frames) out.push_back(painter.paint(f).painting.clone());
    return out;
}

class Threads : public GpuTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(Threads, TheSameBytesOnAnyNumberOfThreads) {
    PaintParams p = presetParams(GetParam());
    testing::CameraPath path;
    const testing::KnownMotionClip clip =
        testing::makeKnownMotionClip(testing::photoPath("fruits.jpg"), {240, 180}, 4, path);
    const std::vector<cv::Mat> one = paintClip(ctx(), clip.frames, p, 1);
    for (size_t threads : {2u, 4u}) {
        const std::vector<cv::Mat> many = paintClip(ctx(), clip.frames, p, threads);
        for (size_t i = 0; i < one.size(); ++i)
            EXPECT_EQ(cv::norm(one[i], many[i], cv::NORM_INF), 0.0) << "frame " << i << " on " << threads << " threads";
    }
}

INSTANTIATE_TEST_SUITE_P(BothStyles, Threads, ::testing::Values("default", "impressionist"));

}  // namespace
}  // namespace impasto
