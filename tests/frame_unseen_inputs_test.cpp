// Both styles on classes of input the defaults were not tuned on, each tested on several members:
// cameras slower than the flow's noise (a slow pan or drift, at four speeds over four photos) and noisy
// stills of many kinds of photo (small and large, smooth and textured, colour and near-grey).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "config/config.hpp"
#include "eval/image_metrics.hpp"
#include "frame/frame_painter.hpp"
#include "support/gpu_test.hpp"
#include "support/known_motion.hpp"

namespace impasto {
namespace {

using testing::GpuTest;

PaintParams styleParams(Style style) {
    PaintParams p = presetParams(style == Style::Curly ? "default" : "impressionist");
    p.style = style;
    return p;
}

const char* styleName(Style s) { return s == Style::Curly ? "curly" : "impressionist"; }

// Each frame's strokes as id -> anchor (curly: C0; impressionist: the centre), and the paintings.
struct Painted {
    std::vector<std::map<uint32_t, glm::vec2>> anchors;
    std::vector<cv::Mat> paintings;
    std::vector<FrameEvent> events;
};

Painted paintAll(gpu::Context& ctx, const std::vector<cv::Mat>& frames, const PaintParams& p) {
    FramePainter painter(ctx, uint32_t(frames[0].cols), uint32_t(frames[0].rows), p);
    Painted out;
    for (const cv::Mat& f : frames) {
        FrameResult r = painter.paint(f);
        std::map<uint32_t, glm::vec2> a;
        if (r.impressionist)
            for (const ImpressionistStroke& s : *r.impressionist) a[s.id] = s.centre;
        else
            for (const Stroke& s : r.strokes) a[s.id] = s.controlPoints[0];
        out.anchors.push_back(std::move(a));
        cv::Mat rgb;
        cv::cvtColor(r.painting, rgb, cv::COLOR_RGBA2RGB);
        out.paintings.push_back(rgb);
        out.events.push_back(r.event);
    }
    return out;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
}

struct SlowPan {
    const char* photo;
    double pxPerFrame;
    double headingDeg;
};

class SlowMotion : public GpuTest, public ::testing::WithParamInterface<std::tuple<Style, SlowPan>> {};

// A camera slower than the flow's noise per frame: over 24 frames the strokes alive from the first frame
// to the last are where the composed true motion took their first anchors.
TEST_P(SlowMotion, StrokesFollowTheComposedTrueMotion) {
    const auto [style, pan] = GetParam();
    const cv::Size size{400, 300};
    constexpr int kFrames = 25;
    testing::CameraPath path;
    const double a = pan.headingDeg * M_PI / 180.0;
    path.panPerFrame = {pan.pxPerFrame * std::cos(a), pan.pxPerFrame * std::sin(a)};
    path.zoomPerFrame = 0;
    path.rotationDegPerFrame = 0;
    path.perspectivePerFrame = {0, 0};
    const testing::KnownMotionClip clip = testing::makeKnownMotionClip(testing::photoPath(pan.photo), size, kFrames, path);
    const Painted painted = paintAll(ctx(), clip.frames, styleParams(style));
    for (size_t t = 1; t < painted.events.size(); ++t) EXPECT_EQ(painted.events[t], FrameEvent::Tracked) << "frame " << t;

    cv::Matx33d composed = cv::Matx33d::eye();
    for (const cv::Matx33d& h : clip.toNext) composed = h * composed;
    std::vector<double> drift;
    for (const auto& [id, first] : painted.anchors.front()) {
        const auto last = painted.anchors.back().find(id);
        if (last == painted.anchors.back().end()) continue;
        const cv::Point2d truth = testing::applyHomography(composed, {first.x, first.y});
        drift.push_back(std::hypot(last->second.x - truth.x, last->second.y - truth.y));
    }
    ASSERT_GE(drift.size(), painted.anchors.front().size() / 2) << "most strokes should live through a slow pan";
    const double m = median(drift);
    const double moved = pan.pxPerFrame * (kFrames - 1);
    EXPECT_LE(m, 0.25) << "the strokes lag the scene (it moved " << moved << " px)";
    std::printf("%s, %s, %.2f px/frame: drift median %.3f px after %.2f px of motion (%zu strokes alive)\n",
                styleName(style), pan.photo, pan.pxPerFrame, m, moved, drift.size());
}

INSTANTIATE_TEST_SUITE_P(
    Pans, SlowMotion,
    ::testing::Combine(::testing::Values(Style::Curly, Style::Impressionist),
                       ::testing::Values(SlowPan{"building.jpg", 0.05, 0}, SlowPan{"baboon.jpg", 0.1, 30},
                                         SlowPan{"home.jpg", 0.15, 200}, SlowPan{"starry_night.jpg", 0.3, 100})),
    [](const auto& info) {
        const SlowPan& p = std::get<1>(info.param);
        return std::string(styleName(std::get<0>(info.param))) + "_" + std::to_string(int(std::lround(p.pxPerFrame * 100))) +
               "cpx";
    });

// A still with sensor noise: the painting barely changes from frame to frame.
class NoisyStill : public GpuTest, public ::testing::WithParamInterface<std::tuple<Style, const char*>> {};

TEST_P(NoisyStill, StaysStill) {
    const auto [style, photo] = GetParam();
    const std::vector<cv::Mat> frames = testing::stillWithNoise(testing::loadPhoto(photo, {640, 480}), 12, 3.0);
    const Painted painted = paintAll(ctx(), frames, styleParams(style));
    double sum = 0, worst = 0;
    for (size_t t = 1; t < painted.paintings.size(); ++t) {
        const double d = meanAbsoluteDifference(painted.paintings[t - 1], painted.paintings[t]);
        sum += d;
        worst = std::max(worst, d);
    }
    const double mean = sum / double(painted.paintings.size() - 1);
    // The goal is 0.8 on every photo; curly holds 0.6.
    const double bound = style == Style::Curly ? 0.6 : 0.8;
    EXPECT_LE(mean, bound) << "mean absolute change between consecutive frames (0-255)";
    std::printf("%s, %s + sigma 3 noise: mean change %.3f, worst %.3f (input itself %.3f)\n", styleName(style), photo,
                mean, worst, meanAbsoluteDifference(frames[0], frames[1]));
}

// The cause on the worst of those photos, measured directly: on their flat areas the dense flow follows
// the noise by pixels, and without keepMeasurableFlow (flowTextureToNoise 0) strokes jump, gaps open and
// strokes are born and deleted every frame.
class FlatNoisyStill : public GpuTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(FlatNoisyStill, FlowIsNotTakenWhereItCannotBeMeasured) {
    const std::vector<cv::Mat> frames = testing::stillWithNoise(testing::loadPhoto(GetParam(), {640, 480}), 8, 3.0);
    PaintParams measured = styleParams(Style::Impressionist), everywhere = measured;
    everywhere.impressionist.flowTextureToNoise = 0.f;
    const auto meanChange = [&](const PaintParams& p) {
        const Painted painted = paintAll(ctx(), frames, p);
        double sum = 0;
        for (size_t t = 1; t < painted.paintings.size(); ++t)
            sum += meanAbsoluteDifference(painted.paintings[t - 1], painted.paintings[t]);
        return sum / double(painted.paintings.size() - 1);
    };
    const double with = meanChange(measured), without = meanChange(everywhere);
    EXPECT_LE(with, 0.25 * without) << "with " << with << ", the flow everywhere " << without;
    std::printf("impressionist, %s + sigma 3 noise: mean change %.3f, with the flow everywhere %.3f\n", GetParam(), with,
                without);
}

INSTANTIATE_TEST_SUITE_P(OpencvDoc, FlatNoisyStill, ::testing::Values("pic1.png", "smarties.png"),
                         testing::photoName);

std::string noisyStillName(const ::testing::TestParamInfo<std::tuple<Style, const char*>>& info) {
    std::string name = std::string(styleName(std::get<0>(info.param))) + "_" + std::get<1>(info.param);
    std::replace_if(name.begin(), name.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); }, '_');
    return name;
}

// Small (upscaled to 640x480) and large, smooth and textured, colour and near-grey.
INSTANTIATE_TEST_SUITE_P(
    OpencvDoc, NoisyStill,
    ::testing::Combine(::testing::Values(Style::Curly, Style::Impressionist),
                       ::testing::Values("baboon.jpg", "starry_night.jpg", "smarties.png", "sudoku.png", "HappyFish.jpg",
                                         "orange.jpg", "left01.jpg", "building.jpg", "pic1.png", "messi5.jpg")),
    noisyStillName);

// Photos where, under the noise, carried curly strokes lie across the edges of the detail map's regions:
// their shapes hold only with the region check's hysteresis.
INSTANTIATE_TEST_SUITE_P(
    Unseen, NoisyStill,
    ::testing::Combine(::testing::Values(Style::Curly), ::testing::Values("aero1.jpg", "butterfly.jpg")),
    noisyStillName);

// Photos with wide areas of weak gradient or smooth shading, whose impressionist strokes turn with the
// noise unless the near-zero test is measured against the frame's noise and holds its verdicts.
INSTANTIATE_TEST_SUITE_P(
    WeakGradients, NoisyStill,
    ::testing::Combine(::testing::Values(Style::Impressionist), ::testing::Values("box.png", "aero1.jpg", "apple.jpg")),
    noisyStillName);

// The causes on those photos, measured directly: without either rule the headings turn several
// times as far each frame. Gradients below the noise's own point where the noise does
// (directionToNoise); gradients at the threshold flip in and out of the fill's support, which turns
// whole filled regions at once (nearZeroHysteresis).
class WeakGradientNoisyStill : public GpuTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(WeakGradientNoisyStill, HeadingsHoldWhereTheGradientIsNoise) {
    const std::vector<cv::Mat> frames = testing::stillWithNoise(testing::loadPhoto(GetParam(), {640, 480}), 6, 3.0);
    const PaintParams both = styleParams(Style::Impressionist);
    PaintParams noNoiseTest = both, noHysteresis = both;
    noNoiseTest.impressionist.directionToNoise = 0.f;
    noHysteresis.impressionist.nearZeroHysteresis = 0.f;
    // The mean turn of a stroke between consecutive frames, in degrees (axial: at most 90).
    const auto meanTurn = [&](const PaintParams& p) {
        FramePainter painter(ctx(), 640, 480, p);
        std::map<uint32_t, float> last;
        double sum = 0;
        long n = 0;
        for (const cv::Mat& f : frames) {
            FrameResult r = painter.paint(f);
            std::map<uint32_t, float> now;
            for (const ImpressionistStroke& s : *r.impressionist) {
                now[s.id] = strokeAngle(s);
                const auto before = last.find(s.id);
                if (before == last.end()) continue;
                const double turn = std::fmod(std::abs(double(strokeAngle(s) - before->second)), M_PI);
                sum += std::min(turn, M_PI - turn) * 180.0 / M_PI;
                ++n;
            }
            last = std::move(now);
        }
        return n ? sum / double(n) : 0.0;
    };
    const double with = meanTurn(both), withoutNoiseTest = meanTurn(noNoiseTest), withoutHysteresis = meanTurn(noHysteresis);
    EXPECT_LE(with, 0.6 * withoutNoiseTest) << "with " << with << " deg, without the noise test " << withoutNoiseTest;
    EXPECT_LE(with, 0.6 * withoutHysteresis) << "with " << with << " deg, without hysteresis " << withoutHysteresis;
    std::printf("impressionist, %s + sigma 3 noise: strokes turn %.2f deg a frame; %.2f without the noise test, "
                "%.2f without hysteresis\n",
                GetParam(), with, withoutNoiseTest, withoutHysteresis);
}

INSTANTIATE_TEST_SUITE_P(OpencvDoc, WeakGradientNoisyStill, ::testing::Values("HappyFish.jpg", "orange.jpg"),
                         testing::photoName);

}  // namespace
}  // namespace impasto
