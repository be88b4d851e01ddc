// A still photo through the whole curly pipeline at 1024x768 on the real driver: no holes,
// faithful colours, a real painting (strokes in several layers), and determinism.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "base/params.hpp"
#include "eval/image_metrics.hpp"
#include "frame/frame_painter.hpp"
#include "support/gpu_test.hpp"

namespace impasto {
namespace {

using testing::GpuTest;

const cv::Size kSize{1024, 768};

cv::Mat rgbOf(const FrameResult& r) {
    cv::Mat rgb;
    cv::cvtColor(r.painting, rgb, cv::COLOR_RGBA2RGB);
    return rgb;
}

FrameResult paint(gpu::Context& ctx, const cv::Mat& rgb, PaintParams p) {
    FramePainter painter(ctx, uint32_t(rgb.cols), uint32_t(rgb.rows), p);
    return painter.paint(rgb);
}

class StillPhoto : public GpuTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(StillPhoto, CoversTheCanvasKeepsColoursAndLooksPainted) {
    cv::Mat rgb = testing::loadPhoto(GetParam(), kSize);
    PaintParams magenta = defaultParams(), green = defaultParams();
    magenta.canvas = {1.f, 0.f, 1.f};
    green.canvas = {0.f, 1.f, 0.f};
    FrameResult a = paint(ctx(), rgb, magenta);
    FrameResult b = paint(ctx(), rgb, green);
    cv::Mat pa = rgbOf(a), pb = rgbOf(b);

    // Coverage: wherever the canvas colour shows through, two canvases give different pixels.
    size_t holes = countCanvasShowThrough(pa, pb, 2);
    EXPECT_EQ(holes, 0u) << "pixels where the canvas shows through";
    EXPECT_EQ(countColourPixels(pa, cv::Vec3b(255, 0, 255), 0), countColourPixels(rgb, cv::Vec3b(255, 0, 255), 0));

    // Fidelity: after a sigma = 4 px blur the painting's colours stay close to the photo's.
    double dE = meanDeltaE76AfterBlur(rgb, pa, 4.0);
    EXPECT_LE(dE, 8.0);
    // ... yet it is not a filtered copy: many strokes, in more than one layer.
    EXPECT_GE(a.strokes.size(), 500u);
    int layersWithStrokes = 0;
    for (int n : a.plan.strokesPerLayer) layersWithStrokes += n > 0;
    EXPECT_GE(layersWithStrokes, 2);
    EXPECT_GT(meanAbsoluteDifference(rgb, pa), 3.0) << "the painting is almost the photo itself";
    RecordProperty("mean_delta_e", std::to_string(dE));
    std::printf("%s at 1024x768: %zu strokes (%d/%d/%d per layer), mean dE76 after a 4 px blur %.2f, %zu holes\n",
                GetParam(), a.strokes.size(), a.plan.strokesPerLayer[0], a.plan.strokesPerLayer[1],
                a.plan.strokesPerLayer[2], dE, holes);
}

INSTANTIATE_TEST_SUITE_P(RealPhotos, StillPhoto, ::testing::Values("fruits.jpg", "baboon.jpg", "building.jpg"));

TEST_F(GpuTest, SameSeedSameBytesOtherSeedOtherPainting) {
    cv::Mat rgb = testing::loadPhoto("starry_night.jpg", {640, 480});
    PaintParams p = defaultParams();
    p.seed = 11;
    FrameResult first = paint(ctx(), rgb, p);
    FrameResult again = paint(ctx(), rgb, p);
    ASSERT_EQ(first.painting.size(), again.painting.size());
    EXPECT_EQ(cv::norm(first.painting, again.painting, cv::NORM_INF), 0.0) << "same seed, different bytes";
    p.seed = 12;
    FrameResult other = paint(ctx(), rgb, p);
    EXPECT_GT(meanAbsoluteDifference(rgbOf(first), rgbOf(other)), 1.0) << "another seed gave the same painting";
}

TEST_F(GpuTest, FixedTessellationDrawsFourQuadsPerSegment) {
    cv::Mat rgb = testing::loadPhoto("fruits.jpg", {320, 240});
    PaintParams p = defaultParams();
    p.curly.tessellation = Tessellation::Fixed;
    FrameResult fixed = paint(ctx(), rgb, p);
    size_t expected = 0;
    // 4(n+2) subcurves for C0..Cn, the first and last reaching on into the caps; a lone C0 is one dab
    for (const Stroke& s : fixed.strokes) expected += s.controlPoints.size() == 1 ? 1 : 4 * (s.controlPoints.size() + 1);
    size_t quads = 0;
    for (uint32_t q : fixed.quadsPerLayer) quads += q;
    EXPECT_EQ(quads, expected);
    p.curly.tessellation = Tessellation::Adaptive;
    FrameResult adaptive = paint(ctx(), rgb, p);
    size_t adaptiveQuads = 0;
    for (uint32_t q : adaptive.quadsPerLayer) adaptiveQuads += q;
    EXPECT_LT(adaptiveQuads, quads) << "adaptive tessellation should need fewer quads";
    EXPECT_LE(meanDeltaE76AfterBlur(rgbOf(fixed), rgbOf(adaptive), 4.0), 2.0) << "and look the same";
}

TEST_F(GpuTest, CanvasColourIsUsedAndTimingsAreReported) {
    cv::Mat rgb = testing::loadPhoto("home.jpg", {320, 240});
    // The tensor field's passes on the GPU, and made by the host (a CPU driver's default).
    for (ComputeSide side : {ComputeSide::Gpu, ComputeSide::Cpu}) {
        SCOPED_TRACE(side == ComputeSide::Gpu ? "field on the GPU" : "field on the host");
        PaintParams p = defaultParams();
        p.curly.fieldOn = side;
        FrameResult r = paint(ctx(), rgb, p);
        for (Stage stage : {Stage::TensorField, Stage::Tracking, Stage::Warping, Stage::Tracing, Stage::Painting,
                            Stage::Readback})
            EXPECT_TRUE(r.stagesMs.count(stage)) << stageName(stage);
        EXPECT_GT(r.stagesMs[Stage::TensorField], 0.0);
        EXPECT_GT(r.stagesMs[Stage::Painting], 0.0);
        EXPECT_GT(r.totalMs, 0.0);
        EXPECT_TRUE(r.passesMs.count("painting"));
        for (const char* pass : {"sobel_tensor", "region_sum", "pyramid_pull", "pyramid_push"})
            EXPECT_EQ(r.passesMs.count(pass), side == ComputeSide::Gpu ? 1u : 0u) << pass;
        // No blur before the gradient: the Sobel pass reads the frame's luminance itself.
        EXPECT_FALSE(r.passesMs.count("luminance"));
    }
}

// The host's field is the GPU's to float rounding (tests/field_host_tensor_test.cpp): the same strokes
// but where a region's mean edge strength or a tensor sits on a threshold, so a few strokes end or
// bend elsewhere. Stills and a clip whose strokes are carried from frame to frame, where such a
// difference could grow.
TEST_F(GpuTest, TheFieldOnEitherSidePaintsAlike) {
    const auto paintings = [&](const std::vector<cv::Mat>& frames, ComputeSide side) {
        PaintParams p = defaultParams();
        p.curly.fieldOn = side;
        FramePainter painter(ctx(), uint32_t(frames[0].cols), uint32_t(frames[0].rows), p);
        std::vector<cv::Mat> out;
        for (const cv::Mat& f : frames) {
            const FrameResult r = painter.paint(f);
            // Each side made the field: the GPU's passes ran, or none did.
            EXPECT_EQ(r.passesMs.count("sobel_tensor"), side == ComputeSide::Gpu ? 1u : 0u);
            out.push_back(rgbOf(r));
        }
        return out;
    };
    const auto compare = [&](const std::vector<cv::Mat>& frames, const char* what) {
        const std::vector<cv::Mat> gpu = paintings(frames, ComputeSide::Gpu), host = paintings(frames, ComputeSide::Cpu);
        for (size_t i = 0; i < frames.size(); ++i) {
            cv::Mat diff, grey;
            cv::absdiff(gpu[i], host[i], diff);
            cv::cvtColor(diff, grey, cv::COLOR_RGB2GRAY);
            const double share = double(cv::countNonZero(grey)) / double(grey.total());
            const double mad = meanAbsoluteDifference(gpu[i], host[i]);
            std::printf("%s frame %zu: %.3f%% of pixels differ, mean absolute difference %.4f\n", what, i,
                        100.0 * share, mad);
            EXPECT_LT(share, 0.01) << what << " frame " << i;
            EXPECT_LT(mad, 0.05) << what << " frame " << i;
        }
    };
    for (const char* photo : {"fruits.jpg", "baboon.jpg", "building.jpg"})
        compare({testing::loadPhoto(photo, {640, 480})}, photo);
    compare(testing::readClip(testing::photoPath("vtest.avi"), 6, {480, 360}), "vtest.avi");
}

// Live colours (a host engine's pipelined mode samples stroke colours on the GPU from the frame) give
// the same strokes the CPU's colours give, within the blur the two samplers differ by; for both styles.
// A whole shininess is raised by squaring (stroke.frag's kWholeShininess), any other by pow(): the
// two must light the strokes alike, and the highlight must follow the exponent.
TEST_F(GpuTest, WholeShininessLightsAsPowDoes) {
    cv::Mat rgb = testing::loadPhoto("fruits.jpg", {320, 240});
    PaintParams p = defaultParams();
    p.curly.light.specular = 0.6f;  // a highlight strong enough to see every level of it
    const auto paintWith = [&](float shininess) {
        p.curly.light.shininess = shininess;
        return rgbOf(paint(ctx(), rgb, p));
    };
    const cv::Mat squared = paintWith(24.f), powered = paintWith(24.0001f), broader = paintWith(5.f);
    EXPECT_LE(cv::norm(squared, powered, cv::NORM_INF), 2.0);
    EXPECT_GT(meanAbsoluteDifference(squared, broader), 0.5) << "the exponent did not change the highlight";
    // 5 = 101b takes two of the squarings, 24 = 11000b two others: each against pow() too.
    EXPECT_LE(cv::norm(broader, paintWith(5.0001f), cv::NORM_INF), 2.0);
}

TEST_F(GpuTest, LiveGpuColoursMatchTheCpuColours) {
    cv::Mat rgb = testing::loadPhoto("fruits.jpg", {320, 240});
    for (Style style : {Style::Curly, Style::Impressionist}) {
        PaintParams p = defaultParams();
        p.style = style;
        FramePainter cpu(ctx(), 320, 240, p), live(ctx(), 320, 240, p);
        FrameResult a = cpu.paint(rgb), b = live.paint(rgb, /*liveColour=*/true);
        const char* name = style == Style::Curly ? "curly" : "impressionist";
        EXPECT_EQ(a.strokes.size(), b.strokes.size()) << name;
        EXPECT_EQ(a.strokeCount(), b.strokeCount()) << name;
        const double mad = meanAbsoluteDifference(rgbOf(a), rgbOf(b));
        EXPECT_GT(mad, 0.0) << name << ": the live colours were not used";
        EXPECT_LE(meanDeltaE76AfterBlur(rgbOf(a), rgbOf(b), 4.0), 6.0) << name;
        std::printf("%s: live against CPU colours, mean |difference| %.2f, dE76 after a 4 px blur %.2f\n", name, mad,
                    meanDeltaE76AfterBlur(rgbOf(a), rgbOf(b), 4.0));
    }
}

}  // namespace
}  // namespace impasto
