// The raw draw: the renderer's own quads drawn with a flat colour, to time what the
// driver charges for the geometry alone, and the pipeline-statistics count of shaded fragments; and
// the mask-only draw, the cheapest textured brush on the same quads.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "base/error.hpp"
#include "base/params.hpp"
#include "frame/frame_input.hpp"
#include "frame/frame_painter.hpp"
#include "frame/gpu_frame.hpp"
#include "gpu/commands.hpp"
#include "gpu/timestamps.hpp"
#include "paint/brushes.hpp"
#include "paint/stroke_quads.hpp"
#include "paint/stroke_renderer.hpp"
#include "strokes/rng.hpp"
#include "strokes/stroke.hpp"
#include "support/gpu_test.hpp"

namespace impasto {
namespace {

using testing::GpuTest;

constexpr uint32_t kW = 128, kH = 96;
const glm::vec3 kWhite{1.f, 1.f, 1.f};

// Everything one submission needs, as the painters hold it.
struct Rig {
    Rig(const gpu::Context& ctx, uint32_t w = kW, uint32_t h = kH, const CurlyParams& curly = {},
        bool opaqueCores = true)
        : recorder(ctx),
          timer(ctx, 8),
          input(ctx, w, h, 1),
          renderer(ctx, w, h, makeBrushAtlas(std::max(1, curly.brushCount)), curly.light, input.image(), 1,
                   opaqueCores) {
        // The frame image must be in its sampled layout whenever a stroke pass runs.
        input.upload(cv::Mat(int(h), int(w), CV_8UC3, cv::Scalar::all(0)));
        VkCommandBuffer cmd = recorder.begin();
        timer.reset(cmd);
        input.recordUpload(cmd, timer);
        recorder.submitAndWait("frame upload");
    }
    gpu::CommandRecorder recorder;
    gpu::GpuTimer timer;
    FrameInput input;  // the renderer samples live colours from its image (unused here)
    StrokeRenderer renderer;
};

// An axis-aligned subcurve quad covering exactly the pixels [x0, x1) x [y - hw, y + hw).
QuadInstance subcurveQuad(float x0, float x1, float y, float hw) {
    QuadInstance q{};
    q.ends = {x0, y, x1, y};
    q.normals = {0.f, 1.f, 0.f, 1.f};
    q.arc = {0.f, x1 - x0, x1 - x0, hw};
    q.colour = packColour({0.2f, 0.4f, 0.6f}, 1.f);
    return q;
}

// A horizontal antialiased straight stroke from (x0, y) to (x1, y): its quad reaches radius + 0.5 px
// beyond the line on every side (straight_stroke.vert), so it covers [x0 - r - 0.5, x1 + r + 0.5) x
// [y - r - 0.5, y + r + 0.5).
QuadInstance straightQuad(float x0, float x1, float y, float radius) {
    QuadInstance q{};
    q.ends = {x0, y, x1, y};
    q.arc = {0.f, 0.f, 0.f, radius};
    q.colour = packColour({0.2f, 0.4f, 0.6f}, 1.f);
    q.brush = kAntialiasedBrush;
    return q;
}

// n disjoint quads of 20 x 10 pixels, one per layer, in a grid; each quad's footprint in *area.
QuadBatch gridBatch(QuadKind kind, int n, size_t* area) {
    QuadBatch b;
    b.kind = kind;
    b.layerStart.push_back(0);
    for (int i = 0; i < n; ++i) {
        float x = 8.f + 30.f * float(i % 4), y = 10.f + 20.f * float(i / 4);
        b.quads.push_back(kind == QuadKind::Subcurve ? subcurveQuad(x, x + 20.f, y + 5.f, 5.f)
                                                     : straightQuad(x + 5.f, x + 15.f, y + 5.f, 4.5f));
        b.layerStart.push_back(uint32_t(b.quads.size()));
        b.strokesPerLayer.push_back(1);
    }
    *area = size_t(n) * 20 * 10;
    return b;
}

// Draws the renderer's quads raw, reads the canvas back, and counts flat-coloured and canvas pixels.
struct RawImage {
    size_t flat = 0, canvas = 0, other = 0;
    uint64_t fragments = 0;
};
RawImage drawRawAndRead(Rig& rig) {
    VkCommandBuffer cmd = rig.recorder.begin();
    rig.timer.reset(cmd);
    rig.renderer.recordRaw(cmd, rig.timer, kWhite, /*readBack=*/true);
    rig.recorder.submitAndWait("raw draw test");
    cv::Mat img = rig.renderer.readback();
    RawImage r;
    const uint8_t* f = StrokeRenderer::kRawColour;
    for (int y = 0; y < img.rows; ++y)
        for (int x = 0; x < img.cols; ++x) {
            cv::Vec4b p = img.at<cv::Vec4b>(y, x);
            if (p == cv::Vec4b(f[0], f[1], f[2], f[3])) ++r.flat;
            else if (p == cv::Vec4b(255, 255, 255, 255)) ++r.canvas;
            else ++r.other;
        }
    r.fragments = rig.renderer.rawFragmentInvocations();
    return r;
}

class RawDraw : public GpuTest, public ::testing::WithParamInterface<QuadKind> {};

TEST_P(RawDraw, FlatColourExactlyUnderTheQuadsAndCountedFragments) {
    Rig rig(ctx());
    size_t area = 0;
    rig.renderer.setQuads(gridBatch(GetParam(), 3, &area));
    RawImage few = drawRawAndRead(rig);
    EXPECT_EQ(few.flat, area) << "flat-coloured pixels";
    EXPECT_EQ(few.canvas, size_t(kW) * kH - area) << "canvas pixels";
    EXPECT_EQ(few.other, 0u);
    EXPECT_GE(few.fragments, few.flat) << "fewer shaded fragments than covered pixels";

    EXPECT_GT(rawDrawMs(rig.recorder, rig.timer, rig.renderer, kWhite), 0.0);
    EXPECT_EQ(rig.renderer.rawFragmentInvocations(), few.fragments) << "same quads, another fragment count";

    rig.renderer.setQuads(gridBatch(GetParam(), 12, &area));
    RawImage many = drawRawAndRead(rig);
    EXPECT_EQ(many.flat, area);
    EXPECT_GT(many.fragments, few.fragments) << "more quads, no more fragments";
    std::printf("%s: 3 quads %zu px, %llu fragments; 12 quads %zu px, %llu fragments\n",
                GetParam() == QuadKind::Subcurve ? "subcurve" : "straight", few.flat,
                (unsigned long long)few.fragments, many.flat, (unsigned long long)many.fragments);
}

INSTANTIATE_TEST_SUITE_P(BothKinds, RawDraw, ::testing::Values(QuadKind::Subcurve, QuadKind::StraightStroke),
                         [](const auto& info) { return info.param == QuadKind::Subcurve ? "Subcurve" : "Straight"; });

// A real curly painting's quads: the painting counts its fragments, and the raw draw of the same
// instance buffer runs and shades the same geometry.
TEST_F(GpuTest, CurlyPaintingCountsFragmentsAndDrawsRaw) {
    cv::Mat rgb = testing::loadPhoto("fruits.jpg", {320, 240});
    PaintParams p = defaultParams();
    FramePainter painter(ctx(), uint32_t(rgb.cols), uint32_t(rgb.rows), p);
    FrameResult painted = painter.paint(rgb);
    EXPECT_GT(painted.fragments, uint64_t(rgb.total())) << "the painting covers the canvas at least once";

    Rig rig(ctx(), uint32_t(rgb.cols), uint32_t(rgb.rows), p.curly);
    QuadBatch batch = buildQuads(painted.strokes, int(p.curly.layers.size()), p.curly);
    FrameResult again;
    paintAndRead(rig.recorder, rig.timer, rig.renderer, batch, p.canvas, false, again);
    EXPECT_EQ(again.fragments, painted.fragments);
    double rawMs = rawDrawMs(rig.recorder, rig.timer, rig.renderer, p.canvas);
    EXPECT_GT(rawMs, 0.0);
    uint64_t raw = rig.renderer.rawFragmentInvocations();
    EXPECT_GT(raw, 0u);
    // Same vertex shaders, same quads: the rasterizer visits the same pixels.
    EXPECT_EQ(raw, painted.fragments);
    std::printf("fruits 320x240: %zu quads, painting %.2f ms, raw %.2f ms (validation on), %llu fragments\n",
                batch.quads.size(), again.stagesMs[Stage::Painting], rawMs, (unsigned long long)raw);

    // The mask-only draw of the same quads runs (validation-clean, as every GPU test), and the painter
    // that drew them measures it too.
    EXPECT_GT(diagnosticDrawMs(rig.recorder, rig.timer, rig.renderer, p.canvas, DiagnosticDraw::MaskOnly), 0.0);
    EXPECT_GT(painter.maskDrawMs(), 0.0);
}

// The opaque-core pass (stroke_core.vert) hides fragments that later opaque paint replaces whole,
// so the painting must be the one that shades every fragment, to the bit: on a photo's strokes (long
// curved ones, caps, fading ones) and on quads made to trip it up: sharp bends whose quads fold over
// each other, strokes shorter than their caps, a faded stroke over an opaque one, and quads under
// and over each other in every order.
TEST_F(GpuTest, OpaqueCoresPaintWhatEveryFragmentPaints) {
    const auto paintBoth = [&](const QuadBatch& batch, uint32_t w, uint32_t h, const PaintParams& p) {
        Rig cores(ctx(), w, h, p.curly, true), every(ctx(), w, h, p.curly, false);
        FrameResult a, b;
        paintAndRead(cores.recorder, cores.timer, cores.renderer, batch, p.canvas, false, a);
        paintAndRead(every.recorder, every.timer, every.renderer, batch, p.canvas, false, b);
        EXPECT_EQ(a.fragments, b.fragments);
        return std::pair{a.painting, b.painting};
    };
    PaintParams p = defaultParams();
    cv::Mat rgb = testing::loadPhoto("fruits.jpg", {480, 360});
    FramePainter painter(ctx(), uint32_t(rgb.cols), uint32_t(rgb.rows), p);
    FrameResult painted = painter.paint(rgb);
    const QuadBatch photo = buildQuads(painted.strokes, int(p.curly.layers.size()), p.curly);
    ASSERT_GT(photo.quads.size(), 1000u);
    auto [withCores, shadedAll] = paintBoth(photo, uint32_t(rgb.cols), uint32_t(rgb.rows), p);
    EXPECT_EQ(cv::norm(withCores, shadedAll, cv::NORM_INF), 0.0) << "fruits 480x360";

    // Zig-zags (a turn of up to 170 degrees at every control point), short and long, wide and thin,
    // opaque and faded, crossing each other.
    for (uint64_t seed = 1; seed <= 4; ++seed) {
        std::vector<Stroke> strokes;
        StrokeRng rng(seed);
        for (int i = 0; i < 80; ++i) {
            Stroke s;
            s.id = uint32_t(i);
            s.layer = i % 3;
            s.widthPx = 3.f + 25.f * rng.uniform01();
            s.colour = {rng.uniform01(), rng.uniform01(), rng.uniform01()};
            s.opacity = i % 7 == 3 ? 0.5f : 1.f;
            s.brush = uint32_t(i % 4);
            glm::vec2 at{10.f + 140.f * rng.uniform01(), 10.f + 100.f * rng.uniform01()};
            const int points = 1 + i % 6;
            for (int c = 0; c < points; ++c) {
                s.controlPoints.push_back(at);
                const float turn = 3.f * (rng.uniform01() - 0.5f) + float(c) * 2.9f;
                at += glm::vec2(std::cos(turn), std::sin(turn)) * (2.f + 14.f * rng.uniform01());
            }
            strokes.push_back(s);
        }
        std::stable_sort(strokes.begin(), strokes.end(),
                         [](const Stroke& a, const Stroke& b) { return a.layer < b.layer; });
        const QuadBatch folded = buildQuads(strokes, 3, p.curly);
        auto [foldedCores, foldedAll] = paintBoth(folded, 160, 120, p);
        EXPECT_EQ(cv::norm(foldedCores, foldedAll, cv::NORM_INF), 0.0) << "zig-zag strokes, seed " << seed;
    }
}

// The mask-only draw is the curly brush without its relief: it has no meaning for straight strokes
// and says so, and the impressionist painter does not run it.
TEST_F(GpuTest, MaskOnlyDrawIsForCurlyQuadsOnly) {
    Rig rig(ctx());
    size_t area = 0;
    rig.renderer.setQuads(gridBatch(QuadKind::StraightStroke, 3, &area));
    VkCommandBuffer cmd = rig.recorder.begin();
    EXPECT_THROW(rig.renderer.recordDiagnostic(cmd, rig.timer, kWhite, DiagnosticDraw::MaskOnly), Error);
    rig.recorder.submitAndWait("nothing");

    cv::Mat rgb = testing::loadPhoto("fruits.jpg", {96, 72});
    PaintParams p = defaultParams();
    p.style = Style::Impressionist;
    FramePainter painter(ctx(), uint32_t(rgb.cols), uint32_t(rgb.rows), p);
    painter.paint(rgb);
    EXPECT_EQ(painter.maskDrawMs(), 0.0);
}

// Straight strokes with a brush texture (Litwinowicz 1997 Color Plates 7-8) are drawn by their own
// pipeline: the texture shapes and shades each stroke. One batch keeps to one kind of brush.
TEST_F(GpuTest, TexturedStraightStrokesShowTheirBrushAndABatchKeepsToOneBrush) {
    Rig rig(ctx());
    size_t area = 0;
    QuadBatch batch = gridBatch(QuadKind::StraightStroke, 3, &area);
    for (QuadInstance& q : batch.quads) {
        q.brush = 1;
        q.arc.w = 8.f;  // wide enough for the texture to show
    }
    FrameResult painted;
    paintAndRead(rig.recorder, rig.timer, rig.renderer, batch, kWhite, false, painted);
    cv::Mat rgba = painted.painting;
    // Across the first stroke's middle: paint, and more than one shade of it (the grey texture).
    std::vector<int> greens;
    for (int x = 12; x < 24; ++x) greens.push_back(rgba.at<cv::Vec4b>(15, x)[1]);
    const auto [lo, hi] = std::minmax_element(greens.begin(), greens.end());
    EXPECT_LT(*hi, 200) << "no stroke under the middle of the first quad";
    EXPECT_GE(*hi - *lo, 3) << "the brush texture does not shade the stroke";

    batch.quads[1].brush = kAntialiasedBrush;
    EXPECT_THROW(rig.renderer.setQuads(batch), Error);
}

}  // namespace
}  // namespace impasto
