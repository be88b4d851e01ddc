// The strokes later opaque ones hide (paint/hidden_strokes.hpp). On the CPU, against a pixel-by-pixel
// reference of the shaders' geometry: never a stroke dropped that a pixel shows, within 1/64 px to
// spare, nearly every one dropped that the reference finds hidden, and every kept one trimmed to
// ranges that hold each pixel centre where it shows, over strokes at the paper's density on canvases
// of several shapes, at every angle (the flat and upright ones too), partly off the canvas, fading,
// textured and extended. On the real driver: the painting without them is the painting with them, but
// for the interpolation's rounding of the trimmed quads' varyings (a level or two at a few pixels in a
// thousand), on stills the code was not tuned on, a clip with fades, a wide canvas, textured brushes
// and boiling strokes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "base/params.hpp"
#include "frame/frame_painter.hpp"
#include "io/brush_files.hpp"
#include "paint/hidden_strokes.hpp"
#include "strokes/parallel_tasks.hpp"
#include "support/gpu_test.hpp"

namespace impasto {
namespace {

using testing::GpuTest;

struct Canvas {
    int width, height;
};

// Strokes as the impressionist style draws them: a centre every 2 px (jittered), radius 1.5-2,
// length 4-10 with the 1-px end extension, in a random order. Some lie exactly flat or upright or
// within 1e-4 rad of it, some reach past the canvas, some are points; `fading` of them have an
// opacity below 1, `textured` a brush texture, and `extend` is the shaders' own extension.
QuadBatch strokesAt(Canvas c, uint32_t seed, float fading = 0.f, float textured = 0.f, float extend = 0.f) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0.f, 1.f);
    QuadBatch batch;
    batch.kind = QuadKind::StraightStroke;
    for (float y = -3.f; y < float(c.height) + 3.f; y += 2.f)
        for (float x = -3.f; x < float(c.width) + 3.f; x += 2.f) {
            float angle = unit(rng) * 6.2831853f;
            const float pick = unit(rng);
            if (pick < 0.05f) angle = 0.f;
            else if (pick < 0.10f) angle = 1.5707963f;
            else if (pick < 0.15f) angle = 1e-4f * (unit(rng) - 0.5f);
            else if (pick < 0.20f) angle = 1.5707963f + 1e-4f * (unit(rng) - 0.5f);
            const float half = pick > 0.98f ? 0.f : 0.5f * (4.f + 6.f * unit(rng)) + 1.f;
            const glm::vec2 centre{x + unit(rng), y + unit(rng)}, dir{std::cos(angle), std::sin(angle)};
            const glm::vec2 a = centre + dir * half, b = centre - dir * half;
            const float opacity = unit(rng) < fading ? 0.5f : 1.f;
            const uint32_t brush = unit(rng) < textured ? 0u : kAntialiasedBrush;
            batch.quads.push_back({{a, b}, glm::vec4(0.f), {extend, 0.f, 0.f, 1.5f + 0.5f * unit(rng)},
                                   packColour({unit(rng), unit(rng), unit(rng)}, opacity), brush, 0.f, 0u});
        }
    std::shuffle(batch.quads.begin(), batch.quads.end(), rng);
    batch.layerStart = {0, uint32_t(batch.quads.size())};
    batch.strokesPerLayer = {uint32_t(batch.quads.size())};
    return batch;
}

// The distance from p to the quad's line, run on by its extension past both ends, in doubles.
double distanceToLine(const QuadInstance& q, double px, double py) {
    const double ax = q.ends.x, ay = q.ends.y, bx = q.ends.z, by = q.ends.w;
    const double len = std::hypot(bx - ax, by - ay);
    const double ux = len > 1e-6 ? (bx - ax) / len : 1.0, uy = len > 1e-6 ? (by - ay) / len : 0.0;
    const double e = q.arc.x;
    const double along = (px - ax) * ux + (py - ay) * uy, across = -(px - ax) * uy + (py - ay) * ux;
    const double beyond = std::max({-e - along, along - len - e, 0.0});
    return std::hypot(beyond, across);
}

// Where a stroke shows: the ranges along its line (from its first end) and across it (to the left of
// its direction) of the pixel centres where it does, as straight_stroke.vert measures them.
struct Showing {
    double alongLo = 1e9, alongHi = -1e9, acrossLo = 1e9, acrossHi = -1e9;
};

// For every stroke, whether the reference finds it hidden: each pixel centre where it can leave paint
// (within radius + 1/2 + spare of its line; a textured one within its rectangle, grown by spare) lies
// within radius - 1/2 - spare of the line of a later stroke of opacity 1 and the antialiased brush.
// Into `showing`, if given, where each stroke shows.
std::vector<bool> referenceHidden(const QuadBatch& batch, Canvas c, double spare, std::vector<Showing>* showing = nullptr) {
    std::vector<uint8_t> covered(size_t(c.width) * size_t(c.height), 0);
    std::vector<bool> hidden(batch.quads.size(), false);
    if (showing) showing->assign(batch.quads.size(), Showing{});
    for (size_t k = batch.quads.size(); k-- > 0;) {
        const QuadInstance& q = batch.quads[k];
        const double r = q.arc.w;
        const bool antialiased = q.brush == kAntialiasedBrush;
        const bool opaque = antialiased && (q.colour >> 24) == 255u;
        const double ax = q.ends.x, ay = q.ends.y, bx = q.ends.z, by = q.ends.w;
        const double len = std::hypot(bx - ax, by - ay);
        const double ux = len > 1e-6 ? (bx - ax) / len : 1.0, uy = len > 1e-6 ? (by - ay) / len : 0.0;
        const auto reaches = [&](double px, double py) {
            if (antialiased) return distanceToLine(q, px, py) < r + 0.5 + spare;
            const double along = (px - ax) * ux + (py - ay) * uy, across = -(px - ax) * uy + (py - ay) * ux;
            return along > -r - q.arc.x - spare && along < len + r + q.arc.x + spare && std::abs(across) < r + spare;
        };
        const int x0 = std::max(0, int(std::floor(std::min(ax, bx) - 4))), x1 = std::min(c.width - 1, int(std::max(ax, bx) + 4));
        const int y0 = std::max(0, int(std::floor(std::min(ay, by) - 4))), y1 = std::min(c.height - 1, int(std::max(ay, by) + 4));
        bool shows = false;
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x)
                if (reaches(x + 0.5, y + 0.5) && !covered[size_t(y) * size_t(c.width) + size_t(x)]) {
                    shows = true;
                    if (!showing) continue;
                    const double dx = x + 0.5 - ax, dy = y + 0.5 - ay;
                    const double along = dx * ux + dy * uy, across = dy * ux - dx * uy;
                    Showing& w = (*showing)[k];
                    w = {std::min(w.alongLo, along), std::max(w.alongHi, along), std::min(w.acrossLo, across),
                         std::max(w.acrossHi, across)};
                }
        hidden[k] = !shows;
        if (!opaque) continue;
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x)
                if (distanceToLine(q, x + 0.5, y + 0.5) <= r - 0.5 - spare) covered[size_t(y) * size_t(c.width) + size_t(x)] = 1;
    }
    return hidden;
}

// A quad without its trim, as the batch gave it.
QuadInstance whole(QuadInstance q) {
    q.arc.y = q.arc.z = 0.f;
    return q;
}

bool sameQuad(const QuadInstance& a, const QuadInstance& b) {
    const QuadInstance wa = whole(a), wb = whole(b);
    return std::memcmp(&wa, &wb, sizeof(QuadInstance)) == 0;
}

// The area of a quad as straight_stroke.vert builds it, whole or trimmed.
double quadArea(const QuadInstance& q) {
    const double len = std::hypot(q.ends.z - q.ends.x, q.ends.w - q.ends.y), r = q.arc.w, e = q.arc.x;
    const double margin = q.brush == kAntialiasedBrush ? 0.5 : 0.0;
    double alongLo = -(r + e + margin), alongHi = len + r + e + margin, acrossLo = -(r + margin), acrossHi = r + margin;
    if (const std::optional<QuadTrim> t = trimOf(q)) {
        alongLo = std::max(alongLo, double(t->alongLo));
        alongHi = std::min(alongHi, double(t->alongHi));
        acrossLo = std::max(acrossLo, double(t->acrossLo));
        acrossHi = std::min(acrossHi, double(t->acrossHi));
    }
    return std::max(alongHi - alongLo, 0.0) * std::max(acrossHi - acrossLo, 0.0);
}

// Drops the hidden strokes of `batch` and checks them against the reference; returns the fraction dropped.
double expectAgreesWithReference(const QuadBatch& batch, Canvas c, const std::string& what) {
    WorkerPool pool(2);
    UsePool use(pool);
    HiddenStrokes hidden(uint32_t(c.width), uint32_t(c.height));
    QuadBatch visible;
    const size_t dropped = hidden.drop(batch, visible);
    EXPECT_EQ(dropped + visible.quads.size(), batch.quads.size()) << what;
    EXPECT_EQ(visible.layerStart, (std::vector<uint32_t>{0, uint32_t(visible.quads.size())})) << what;
    // Which strokes were kept: the visible quads are the batch's own in order, but for their trims.
    std::vector<bool> kept(batch.quads.size(), false);
    std::vector<size_t> keptAs(batch.quads.size(), 0);
    size_t next = 0;
    for (size_t i = 0; i < batch.quads.size() && next < visible.quads.size(); ++i)
        if (sameQuad(batch.quads[i], visible.quads[next])) {
            kept[i] = true;
            keptAs[i] = next++;
        }
    EXPECT_EQ(next, visible.quads.size()) << what << ": the visible quads are not the batch's, in order";
    // A stroke some pixel shows, with 1/64 px to spare, is never dropped, and its trimmed quad holds
    // each such pixel centre with more than a rasterizer's 1/16 px snapping to spare.
    std::vector<Showing> showing;
    const std::vector<bool> safe = referenceHidden(batch, c, 1.0 / 64.0, &showing);
    size_t cut = 0, trimmed = 0;
    double wholeArea = 0, drawnArea = 0;
    for (size_t i = 0; i < batch.quads.size(); ++i) {
        if (!kept[i]) continue;
        const QuadInstance& q = visible.quads[keptAs[i]];
        wholeArea += quadArea(batch.quads[i]);
        drawnArea += quadArea(q);
        const std::optional<QuadTrim> t = trimOf(q);
        if (!t) continue;
        ++trimmed;
        const Showing& w = showing[i];
        if (safe[i]) continue;
        constexpr double kSnap = 1.0 / 16.0;
        if (t->alongLo > w.alongLo - kSnap || t->alongHi < w.alongHi + kSnap || t->acrossLo > w.acrossLo - kSnap ||
            t->acrossHi < w.acrossHi + kSnap)
            ++cut;
    }
    EXPECT_EQ(cut, 0u) << what << ": kept strokes trimmed short of a pixel that shows";
    if (!visible.quads.empty()) {
        EXPECT_GT(trimmed, visible.quads.size() * 9 / 10) << what;
    }
    const std::vector<bool> exact = referenceHidden(batch, c, 0.0);
    const std::vector<bool> loose = referenceHidden(batch, c, 1.0 / 32.0 + 1e-3);
    size_t wrong = 0, found = 0, hiddenExact = 0, missed = 0;
    for (size_t i = 0; i < batch.quads.size(); ++i) {
        if (!kept[i] && !safe[i]) ++wrong;
        if (!kept[i]) ++found;
        if (exact[i]) ++hiddenExact;
        if (loose[i] && kept[i] && batch.quads[i].brush == kAntialiasedBrush) ++missed;
    }
    EXPECT_EQ(wrong, 0u) << what << ": strokes dropped that a pixel shows";
    // Every antialiased stroke the reference finds hidden with the code's own spare and a little more is
    // dropped (but for a few nearly flat or upright ones, whose bounds the code widens by up to 0.02 px).
    EXPECT_LE(double(missed), 0.002 * double(batch.quads.size())) << what;
    std::printf("%s: %zu strokes, %zu dropped, %zu hidden exactly, %zu kept that the reference drops; the kept "
                "drawn over %.0f%% of their quads' area\n",
                what.c_str(), batch.quads.size(), found, hiddenExact, missed,
                wholeArea > 0 ? 100.0 * drawnArea / wholeArea : 0.0);
    return double(found) / double(batch.quads.size());
}

TEST(HiddenStrokes, DropsOnlyStrokesNoPixelShowsOnCanvasesOfEveryShape) {
    const std::vector<Canvas> canvases = {{160, 120}, {333, 251}, {97, 61}, {700, 9}, {7, 300}, {1, 1}};
    uint32_t seed = 1;
    for (Canvas c : canvases) {
        const QuadBatch batch = strokesAt(c, seed++);
        const double fraction = expectAgreesWithReference(batch, c, std::to_string(c.width) + "x" + std::to_string(c.height));
        // At the paper's density a good part of the strokes lies buried.
        if (c.width >= 97 && c.height >= 61) {
            EXPECT_GT(fraction, 0.15) << c.width << "x" << c.height;
        }
    }
}

TEST(HiddenStrokes, FadingAndTexturedStrokesHideNothingAndExtendedOnesReachFurther) {
    const Canvas c{160, 120};
    const QuadBatch fading = strokesAt(c, 11, 0.3f);
    const QuadBatch textured = strokesAt(c, 12, 0.f, 0.3f);
    const QuadBatch extended = strokesAt(c, 13, 0.f, 0.f, 1.5f);
    expectAgreesWithReference(fading, c, "30% fading");
    expectAgreesWithReference(textured, c, "30% textured");
    expectAgreesWithReference(extended, c, "extended by 1.5 px");
    // Nothing opaque: only the strokes that reach no pixel of the canvas go.
    const QuadBatch allFading = strokesAt(c, 14, 1.f);
    EXPECT_LT(expectAgreesWithReference(allFading, c, "all fading"), 0.01);
}

TEST(QuadTrim, RoundsOutwardToTheSixtyFourthAndLeavesWholeWhatItCannotHold) {
    QuadInstance q{};
    EXPECT_FALSE(trimOf(q).has_value());  // the builders' quads are whole
    ASSERT_TRUE(setTrim(q, {-3.3f, 12.01f, -2.5f, 0.2f}));
    const std::optional<QuadTrim> t = trimOf(q);
    ASSERT_TRUE(t.has_value());
    EXPECT_FLOAT_EQ(t->alongLo, -3.3125f);  // -212 / 64
    EXPECT_FLOAT_EQ(t->alongHi, 12.015625f);
    EXPECT_FLOAT_EQ(t->acrossLo, -2.5f);  // exact already
    EXPECT_FLOAT_EQ(t->acrossHi, 0.203125f);
    EXPECT_EQ(q.arc.x, 0.f);
    EXPECT_EQ(q.arc.w, 0.f);
    // Beyond the 16 bits, empty, or not a number: the quad stays (or goes back to) whole.
    for (const QuadTrim& bad : {QuadTrim{-600.f, 1.f, -1.f, 1.f}, QuadTrim{0.f, 512.f, -1.f, 1.f},
                                QuadTrim{1.f, 1.f, -1.f, 1.f}, QuadTrim{0.f, 1.f, 2.f, -2.f},
                                QuadTrim{std::nanf(""), 1.f, -1.f, 1.f}}) {
        QuadInstance r = q;
        EXPECT_FALSE(setTrim(r, bad));
        EXPECT_FALSE(trimOf(r).has_value());
    }
}

TEST(HiddenStrokes, TheSameOnOneThreadAndOnTwo) {
    const Canvas c{333, 251};
    const QuadBatch batch = strokesAt(c, 21, 0.1f, 0.1f);
    HiddenStrokes one(uint32_t(c.width), uint32_t(c.height)), two(uint32_t(c.width), uint32_t(c.height));
    QuadBatch a, b;
    one.drop(batch, a);
    {
        WorkerPool pool(2);
        UsePool use(pool);
        two.drop(batch, b);
        // The storage is reused: a second call gives the same.
        two.drop(batch, b);
    }
    ASSERT_EQ(a.quads.size(), b.quads.size());
    EXPECT_EQ(std::memcmp(a.quads.data(), b.quads.data(), a.quads.size() * sizeof(QuadInstance)), 0);
}

TEST(HiddenStrokes, KeepsWideColoursWithTheirQuadsAndRefusesOtherBatches) {
    const Canvas c{97, 61};
    QuadBatch batch = strokesAt(c, 31);
    batch.wide = true;
    for (size_t i = 0; i < batch.quads.size(); ++i) batch.wideColours.push_back(glm::vec4(float(i), 0.f, 0.f, 1.f));
    HiddenStrokes hidden(uint32_t(c.width), uint32_t(c.height));
    QuadBatch visible;
    hidden.drop(batch, visible);
    ASSERT_EQ(visible.wideColours.size(), visible.quads.size());
    for (size_t k = 0; k < visible.quads.size(); ++k) {
        const size_t i = size_t(visible.wideColours[k].x);
        EXPECT_TRUE(sameQuad(batch.quads[i], visible.quads[k])) << k;
    }
    batch.wideColours.pop_back();
    EXPECT_THROW(hidden.drop(batch, visible), Error);
    QuadBatch curly;
    curly.kind = QuadKind::Subcurve;
    EXPECT_THROW(hidden.drop(curly, visible), Error);
}

// --- On the real driver: the same painting without the hidden strokes, and fewer fragments. ---

PaintParams impressionistOn(ComputeSide side) {
    PaintParams p = defaultParams();
    p.style = Style::Impressionist;
    p.impressionist.hiddenStrokesOn = side;
    return p;
}

// Paints the frames both ways; expects the same painting and, at the paper's density, many strokes left
// out and many fewer fragments shaded. The trimmed quads' varyings are the whole quads' at every pixel
// but for the interpolation's rounding, which moves an alpha by about 1e-5 and so a blended value across
// a rounding boundary now and then: at most 2 levels (of 255) at under 0.5% of the values; a pixel left
// out that shows would be off by the difference between two strokes' colours. A batch of textured
// strokes alone has nothing opaque to hide them under (`fewer` false).
void expectSamePaintings(gpu::Context& ctx, const std::vector<cv::Mat>& frames, PaintParams p, const std::string& what,
                         FrameDepth depth = FrameDepth::Eight, bool fewer = true) {
    p.impressionist.hiddenStrokesOn = ComputeSide::Gpu;
    PaintParams q = p;
    q.impressionist.hiddenStrokesOn = ComputeSide::Cpu;
    FramePainter all(ctx, uint32_t(frames[0].cols), uint32_t(frames[0].rows), p, 0, depth);
    FramePainter visible(ctx, uint32_t(frames[0].cols), uint32_t(frames[0].rows), q, 0, depth);
    for (size_t f = 0; f < frames.size(); ++f) {
        const FrameResult a = all.paint(frames[f]);
        const FrameResult b = visible.paint(frames[f]);
        ASSERT_EQ(a.painting.size(), b.painting.size());
        cv::Mat diff;
        cv::absdiff(a.painting, b.painting, diff);
        diff = diff.reshape(1);
        diff.convertTo(diff, CV_32F, depth == FrameDepth::Wide ? 255.0 : 1.0);  // in levels of 255
        const double largest = cv::norm(diff, cv::NORM_INF);
        const double differ = double(cv::countNonZero(diff > 0.5f)) / double(diff.total());
        EXPECT_LE(largest, 2.0) << what << ", frame " << f;
        EXPECT_LT(differ, 0.005) << what << ", frame " << f;
        const uint32_t drawn = b.quadsPerLayer.at(0), every = a.quadsPerLayer.at(0);
        if (fewer) {
            EXPECT_LT(double(drawn), 0.85 * double(every)) << what << ", frame " << f;
            EXPECT_LT(double(b.fragments), 0.8 * double(a.fragments)) << what << ", frame " << f;
        } else {
            EXPECT_EQ(drawn, every) << what << ", frame " << f;
        }
        if (f == frames.size() - 1)
            std::printf("%s, frame %zu: %u of %u quads drawn (%.1f%% left out), %.1f%% of the fragments; %.3f%% of "
                        "the values differ, by up to %.2f levels\n",
                        what.c_str(), f, drawn, every, 100.0 * (1.0 - double(drawn) / double(every)),
                        100.0 * double(b.fragments) / double(std::max<uint64_t>(a.fragments, 1)), 100.0 * differ,
                        largest);
    }
}

TEST_F(GpuTest, WithoutTheHiddenStrokesStillsPaintTheSame) {
    // Photos the code was not tuned on, at the product's size and at odd ones.
    const std::vector<std::pair<std::string, cv::Size>> stills = {
        {"HappyFish.jpg", {640, 480}}, {"messi5.jpg", {333, 251}}, {"orange.jpg", {257, 130}}, {"butterfly.jpg", {480, 640}}};
    for (const auto& [name, size] : stills)
        expectSamePaintings(ctx(), {testing::loadPhoto(name, size)}, impressionistOn(ComputeSide::Cpu), name);
}

TEST_F(GpuTest, WithoutTheHiddenStrokesAClipWithFadesAndBoilingPaintsTheSame) {
    const std::vector<cv::Mat> frames = testing::readClip(testing::photoPath("vtest.avi"), 5, {320, 240});
    ASSERT_EQ(frames.size(), 5u);
    PaintParams p = impressionistOn(ComputeSide::Cpu);
    p.impressionist.fadeFrames = 3;  // fading strokes born and deleted every frame
    expectSamePaintings(ctx(), frames, p, "vtest.avi, fades");
    p.coherence.boilPx = 0.7f;
    expectSamePaintings(ctx(), frames, p, "vtest.avi, boiling");
}

TEST_F(GpuTest, WithoutTheHiddenStrokesTheWideCanvasAndTexturedBrushesPaintTheSame) {
    const cv::Mat rgb = testing::loadPhoto("aero1.jpg", {320, 240});
    cv::Mat wide;
    rgb.convertTo(wide, CV_32F, 1.3);  // highlights above white, which the half-float canvas keeps
    expectSamePaintings(ctx(), {wide}, impressionistOn(ComputeSide::Cpu), "aero1.jpg, wide", FrameDepth::Wide);
    PaintParams brushed = impressionistOn(ComputeSide::Cpu);
    brushed.curly.userBrushes = readBrushDir(std::string(IMPASTO_SOURCE_DIR) + "/bench/brushes");
    expectSamePaintings(ctx(), {rgb}, brushed, "aero1.jpg, the shipped brushes", FrameDepth::Eight, false);
}

}  // namespace
}  // namespace impasto
