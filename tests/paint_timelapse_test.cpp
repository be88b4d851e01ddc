// The time-lapse's frames drawn incrementally (FramePainter::growPrefix: each frame's new quads onto the
// last frame's canvas) against the same prefixes drawn from a cleared canvas (paintPrefix), in both
// styles, on the wide canvas and with colour brushes: the same bytes, and the last frame the still (an
// impressionist still on a CPU driver, drawn from the quads hidden_strokes trims, but for the rounding
// of their interpolated values).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "base/params.hpp"
#include "frame/compute_side.hpp"
#include "frame/frame_painter.hpp"
#include "io/brush_files.hpp"
#include "support/gpu_test.hpp"

namespace impasto {
namespace {

using testing::GpuTest;

const cv::Size kSize{160, 120};

// The largest difference between two paintings, in bytes (or, wide, in 1/255ths).
double largestDifference(const cv::Mat& a, const cv::Mat& b) {
    if (a.size() != b.size() || a.type() != b.type()) return 1e9;
    return cv::norm(a, b, cv::NORM_INF) * (a.depth() == CV_8U ? 1.0 : 255.0);
}

// Paints `frame`, grows its time-lapse over a few rising prefixes (one repeated, one after a smaller
// restart), then draws each of them again from scratch and compares.
void expectGrowingEqualsFromScratch(gpu::Context& ctx, const cv::Mat& frame, const PaintParams& p,
                                    FrameDepth depth, const char* what) {
    FramePainter painter(ctx, uint32_t(frame.cols), uint32_t(frame.rows), p, 0, depth);
    const cv::Mat still = painter.paint(frame).painting.clone();
    const size_t n = painter.lastQuadCount();
    ASSERT_GT(n, 100u) << what;
    // Prefixes that end mid-layer and mid-stroke; a repeat draws nothing new; the fall to n / 5 starts
    // a new canvas, and the rise from there grows it again.
    const std::vector<size_t> prefixes = {n / 7, n / 3, n / 3, n / 2 + 1, (4 * n) / 5, n / 5, n / 2, n};
    std::vector<cv::Mat> grown;
    for (size_t quads : prefixes) grown.push_back(painter.growPrefix(quads).clone());
    double largest = 0;
    for (size_t i = 0; i < prefixes.size(); ++i) {
        const cv::Mat scratch = painter.paintPrefix(prefixes[i]);
        const double d = largestDifference(grown[i], scratch);
        largest = std::max(largest, d);
        EXPECT_EQ(d, 0.0) << what << ": the prefix of " << prefixes[i] << " of " << n << " quads";
    }
    // Every prefix draws every quad whole; the still leaves out or trims what later opaque paint hides.
    if (p.style == Style::Impressionist && !onGpu(ctx, p.impressionist.hiddenStrokesOn)) {
        EXPECT_LE(largestDifference(grown.back(), still), 2.0) << what << ": the last frame is not the still";
        cv::Mat differ;
        cv::absdiff(grown.back(), still, differ);
        differ = differ.reshape(1) * (differ.depth() == CV_8U ? 1.0 : 255.0) > 0.5;
        EXPECT_LT(cv::countNonZero(differ), int(differ.total() / 200)) << what << ": the last frame is not the still";
    } else {
        EXPECT_EQ(largestDifference(grown.back(), still), 0.0) << what << ": the last frame is not the still";
    }
    // A time-lapse that shows nothing happening would pass the above: the prefixes must differ.
    EXPECT_GT(largestDifference(grown[0], grown[3]), 0.0) << what;
    EXPECT_GT(largestDifference(grown[3], still), 0.0) << what;
    std::printf("%s: %zu quads, %zu prefixes grown, largest difference from scratch %.3f\n", what, n,
                prefixes.size(), largest);
}

TEST_F(GpuTest, TimelapseGrownFramesEqualTheirPrefixesFromScratch) {
    const cv::Mat rgb = testing::loadPhoto("fruits.jpg", kSize);
    PaintParams curly = defaultParams();
    expectGrowingEqualsFromScratch(ctx(), rgb, curly, FrameDepth::Eight, "curly");
    PaintParams impressionist = defaultParams();
    impressionist.style = Style::Impressionist;
    expectGrowingEqualsFromScratch(ctx(), rgb, impressionist, FrameDepth::Eight, "impressionist");
}

TEST_F(GpuTest, TimelapseGrowsOnTheWideCanvasAndWithColourBrushes) {
    const cv::Mat rgb = testing::loadPhoto("fruits.jpg", kSize);
    // A wide frame with highlights above white, which the half-float canvas keeps.
    cv::Mat wide;
    rgb.convertTo(wide, CV_32F, 1.3);
    PaintParams curly = defaultParams();
    expectGrowingEqualsFromScratch(ctx(), wide, curly, FrameDepth::Wide, "curly, wide");
    PaintParams impressionist = defaultParams();
    impressionist.style = Style::Impressionist;
    expectGrowingEqualsFromScratch(ctx(), wide, impressionist, FrameDepth::Wide, "impressionist, wide");
    // The shipped brushes, the colour dab among them.
    PaintParams brushed = defaultParams();
    brushed.curly.userBrushes = readBrushDir((std::string(IMPASTO_SOURCE_DIR) + "/bench/brushes"));
    bool colour = false;
    for (const UserBrush& b : brushed.curly.userBrushes) colour = colour || !b.rgba.empty();
    ASSERT_TRUE(colour) << "bench/brushes has no colour brush";
    expectGrowingEqualsFromScratch(ctx(), rgb, brushed, FrameDepth::Eight, "curly, shipped brushes");
    brushed.style = Style::Impressionist;
    expectGrowingEqualsFromScratch(ctx(), rgb, brushed, FrameDepth::Eight, "impressionist, shipped brushes");
}

}  // namespace
}  // namespace impasto
