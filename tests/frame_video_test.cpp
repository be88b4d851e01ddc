// Curly video with temporal coherence (Chen 2011 §3.2-3.4) on real content, on the real driver:
// anchors ride the known motion, strokes survive, the painting is steadier than per-frame
// painting, a noisy still stays still, cuts repaint, and no frame shows the canvas.
#include <algorithm>
#include <map>
#include <optional>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "eval/image_metrics.hpp"
#include "eval/temporal_error.hpp"
#include "frame/frame_painter.hpp"
#include "io/video_io.hpp"
#include "support/gpu_test.hpp"
#include "support/known_motion.hpp"

namespace impasto {
namespace {

using testing::GpuTest;

cv::Mat rgbOf(const FrameResult& r) {
    cv::Mat rgb;
    cv::cvtColor(r.painting, rgb, cv::COLOR_RGBA2RGB);
    return rgb;
}

std::vector<cv::Mat> paintAll(gpu::Context& ctx, const std::vector<cv::Mat>& frames, PaintParams p,
                              std::vector<FrameResult>* results = nullptr) {
    FramePainter painter(ctx, uint32_t(frames[0].cols), uint32_t(frames[0].rows), p);
    std::vector<cv::Mat> out;
    for (const cv::Mat& f : frames) {
        FrameResult r = painter.paint(f);
        out.push_back(rgbOf(r));
        if (results) {
            r.field = {};
            r.detail.clear();
            r.painting.release();
            results->push_back(std::move(r));
        }
    }
    return out;
}

std::vector<cv::Mat> readFrames(const std::string& path, int n) {
    auto source = FrameSource::open(path);
    std::vector<cv::Mat> frames;
    cv::Mat f;
    while (int(frames.size()) < n && source->read(f)) frames.push_back(f.clone());
    return frames;
}

double percentile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

struct AnchorFigures {
    double median = 0, p90 = 0, survival = 0;
};

// Against the true homographies: where each stroke's anchor C0 went, and which strokes that stay
// in view live on into the next frame.
AnchorFigures anchorFigures(const testing::KnownMotionClip& clip, const std::vector<FrameResult>& results) {
    std::vector<double> errors;
    long inView = 0, survived = 0;
    for (size_t t = 0; t + 1 < results.size(); ++t) {
        std::map<uint32_t, glm::vec2> next;
        for (const Stroke& s : results[t + 1].strokes) next[s.id] = s.controlPoints[0];
        const int w = clip.frames[0].cols, h = clip.frames[0].rows;
        for (const Stroke& s : results[t].strokes) {
            cv::Point2d truth = testing::applyHomography(clip.toNext[t], {s.controlPoints[0].x, s.controlPoints[0].y});
            if (truth.x < 0 || truth.y < 0 || truth.x >= w || truth.y >= h) continue;
            ++inView;
            auto it = next.find(s.id);
            if (it == next.end()) continue;
            ++survived;
            errors.push_back(std::hypot(it->second.x - truth.x, it->second.y - truth.y));
        }
    }
    return {percentile(errors, 0.5), percentile(errors, 0.9), inView ? double(survived) / double(inView) : 0};
}

class KnownMotion : public GpuTest, public ::testing::WithParamInterface<cv::Size> {};

TEST_P(KnownMotion, AnchorsRideTheTrueMotionAndStrokesSurvive) {
    cv::Size size = GetParam();
    testing::KnownMotionClip clip = testing::makeKnownMotionClip(testing::photoPath("fruits.jpg"), size, 20);
    std::vector<FrameResult> results;
    std::vector<cv::Mat> on = paintAll(ctx(), clip.frames, defaultParams(), &results);
    for (size_t t = 1; t < results.size(); ++t) EXPECT_EQ(results[t].event, FrameEvent::Tracked) << "frame " << t;

    AnchorFigures f = anchorFigures(clip, results);
    EXPECT_LE(f.median, 0.5);
    EXPECT_LE(f.p90, 2.0);
    EXPECT_GE(f.survival, 0.97);
    RecordProperty("anchor_error_median_px", std::to_string(f.median));
    RecordProperty("anchor_error_p90_px", std::to_string(f.p90));
    RecordProperty("survival", std::to_string(f.survival));

    // Steadier than painting every frame from scratch.
    PaintParams offParams = defaultParams();
    offParams.coherence.enabled = false;
    std::vector<cv::Mat> off = paintAll(ctx(), clip.frames, offParams);
    TemporalError eOn = temporalWarpingError(clip.frames, on), eOff = temporalWarpingError(clip.frames, off);
    EXPECT_LE(eOn.error, 0.5 * eOff.error) << "on " << eOn.error << " off " << eOff.error << " floor " << eOn.inputFloor;
    RecordProperty("warping_error_on", std::to_string(eOn.error));
    RecordProperty("warping_error_off", std::to_string(eOff.error));
    std::printf("known motion %dx%d: anchor median %.3f px, p90 %.3f px, survival %.4f; warping error on %.5f off %.5f "
                "floor %.5f\n", size.width, size.height, f.median, f.p90, f.survival, eOn.error, eOff.error,
                eOn.inputFloor);
}

INSTANTIATE_TEST_SUITE_P(Sizes, KnownMotion, ::testing::Values(cv::Size(640, 480), cv::Size(1024, 768)));

// Chen 2011's point is coherence: under a virtual camera over photos, curly flickers within a small multiple of
// what the input's own flow errors and resampling cost (the floor, eval/temporal_error.hpp). The paths are
// bench/known_motion_clip.cpp's walk (the default CameraPath) and fast one (9 px, 2% zoom, 1 degree a frame).
struct CoherenceClip {
    const char* photo;
    bool fast;
};

class CurlyCoherence : public GpuTest, public ::testing::WithParamInterface<CoherenceClip> {};

TEST_P(CurlyCoherence, WarpingErrorStaysWithin12TimesTheInputsFloor) {
    const CoherenceClip c = GetParam();
    const testing::CameraPath path = c.fast ? testing::CameraPath{{9.0, -6.0}, 0.02, 1.0, {0, 0}, 2} : testing::CameraPath{};
    const testing::KnownMotionClip clip = testing::makeKnownMotionClip(testing::photoPath(c.photo), {640, 480}, 20, path);
    const TemporalError e = temporalWarpingError(clip.frames, paintAll(ctx(), clip.frames, defaultParams()));
    const double ratio = e.error / e.inputFloor;
    EXPECT_LE(ratio, 12.0) << "error " << e.error << " floor " << e.inputFloor;
    std::printf("curly on %s, %s 640x480 x 20: error / floor %.2f\n", c.photo, c.fast ? "fast" : "walk", ratio);
}

INSTANTIATE_TEST_SUITE_P(OpencvDoc, CurlyCoherence,
                         ::testing::Values(CoherenceClip{"squirrel_cls.jpg", false}, CoherenceClip{"aero3.jpg", false},
                                           CoherenceClip{"leuvenB.jpg", false}, CoherenceClip{"leuvenB.jpg", true}),
                         [](const ::testing::TestParamInfo<CoherenceClip>& info) {
                             std::string name = info.param.photo;
                             name = name.substr(0, name.find('.')) + (info.param.fast ? "_fast" : "_walk");
                             return name;
                         });

class RealClip : public GpuTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(RealClip, CoherenceHalvesTheWarpingErrorOnTheFirst30Frames) {
    std::vector<cv::Mat> frames = readFrames(testing::photoPath(GetParam()), 30);
    ASSERT_EQ(frames.size(), 30u);
    PaintParams offParams = defaultParams();
    offParams.coherence.enabled = false;
    TemporalError eOn = temporalWarpingError(frames, paintAll(ctx(), frames, defaultParams()));
    TemporalError eOff = temporalWarpingError(frames, paintAll(ctx(), frames, offParams));
    EXPECT_LE(eOn.error, 0.5 * eOff.error) << "on " << eOn.error << " off " << eOff.error;
    std::printf("%s: warping error on %.5f off %.5f (ratio %.3f) floor %.5f\n", GetParam(), eOn.error, eOff.error,
                eOn.error / eOff.error, eOn.inputFloor);
}

INSTANTIATE_TEST_SUITE_P(OpencvDoc, RealClip, ::testing::Values("vtest.avi", "tree.avi"));

TEST_F(GpuTest, ANoisyStillStaysStill) {
    cv::Mat photo = testing::loadPhoto("fruits.jpg", {640, 480});
    std::vector<cv::Mat> frames = testing::stillWithNoise(photo, 12, 3.0);
    std::vector<cv::Mat> out = paintAll(ctx(), frames, defaultParams());
    double worst = 0, sum = 0;
    for (size_t t = 1; t < out.size(); ++t) {
        double mad = meanAbsoluteDifference(out[t - 1], out[t]);
        worst = std::max(worst, mad);
        sum += mad;
    }
    double mean = sum / double(out.size() - 1);
    EXPECT_LE(mean, 1.0) << "mean absolute change between consecutive frames (0-255)";
    std::printf("still + sigma 3 noise: mean change %.3f, worst %.3f (input itself %.3f)\n", mean, worst,
                meanAbsoluteDifference(frames[0], frames[1]));
}

TEST_F(GpuTest, NoFrameShowsTheCanvasAcrossCutsAndFastMotion) {
    // Megamind.avi has cuts; a fast pan follows. Painted twice on two canvases: where the canvas
    // shows through, the two differ.
    std::vector<cv::Mat> frames = readFrames(testing::photoPath("Megamind.avi"), 40);
    for (cv::Mat& f : frames) cv::resize(f, f, {360, 264}, 0, 0, cv::INTER_AREA);
    testing::KnownMotionClip fast = testing::makeKnownMotionClip(testing::photoPath("baboon.jpg"), {360, 264}, 8,
                                                        testing::CameraPath{{14.0, -9.0}, 0.03, 1.5, {0, 0}, 1});
    frames.insert(frames.end(), fast.frames.begin(), fast.frames.end());
    PaintParams magenta = defaultParams(), green = defaultParams();
    magenta.canvas = {1, 0, 1};
    green.canvas = {0, 1, 0};
    std::vector<FrameResult> results;
    std::vector<cv::Mat> a = paintAll(ctx(), frames, magenta, &results), b = paintAll(ctx(), frames, green);
    int cuts = 0;
    for (size_t t = 0; t < a.size(); ++t) {
        EXPECT_EQ(countCanvasShowThrough(a[t], b[t], 2), 0u) << "frame " << t << " (" << toString(results[t].event) << ")";
        cuts += results[t].event == FrameEvent::Cut;
    }
    EXPECT_GE(cuts, 1) << "the cut into the fast pan was not detected";
}

// The clip schedule (each frame's CPU stages while the GPU paints the frame before) paints what the
// synchronous one does, frame for frame, across a cut, in both styles; its results come one call late
// and carry their own frame's figures.
TEST_F(GpuTest, TheOverlappedSchedulePaintsTheSameFramesOneCallLate) {
    std::vector<cv::Mat> frames = readFrames(testing::photoPath("vtest.avi"), 5);
    frames.push_back(readFrames(testing::photoPath("fruits.jpg"), 1).at(0));
    for (cv::Mat& f : frames) cv::resize(f, f, {200, 150}, 0, 0, cv::INTER_AREA);
    for (Style style : {Style::Curly, Style::Impressionist}) {
        PaintParams p = defaultParams();
        p.style = style;
        std::vector<FrameResult> synchronous;
        const std::vector<cv::Mat> expected = paintAll(ctx(), frames, p, &synchronous);
        FramePainter painter(ctx(), 200, 150, p);
        std::vector<FrameResult> overlapped;
        for (const cv::Mat& f : frames) {
            std::optional<FrameResult> r = painter.paintOverlapped(f);
            EXPECT_EQ(r.has_value(), &f != &frames.front()) << "a result is the frame before's";
            if (r) overlapped.push_back(std::move(*r));
        }
        std::optional<FrameResult> last = painter.finishOverlapped();
        ASSERT_TRUE(last.has_value());
        overlapped.push_back(std::move(*last));
        EXPECT_FALSE(painter.finishOverlapped().has_value());
        ASSERT_EQ(overlapped.size(), frames.size());
        bool cut = false;
        for (size_t t = 0; t < frames.size(); ++t) {
            const FrameResult& r = overlapped[t];
            EXPECT_EQ(r.index, synchronous[t].index);
            EXPECT_EQ(r.event, synchronous[t].event) << "frame " << t;
            EXPECT_EQ(r.strokeCount(), synchronous[t].strokeCount()) << "frame " << t;
            EXPECT_GT(r.stagesMs.at(Stage::Painting), 0.0) << "frame " << t;
            EXPECT_GT(r.totalMs, 0.0) << "frame " << t;
            EXPECT_EQ(cv::norm(rgbOf(r), expected[t], cv::NORM_INF), 0.0) << "frame " << t;
            cut = cut || r.event == FrameEvent::Cut;
        }
        EXPECT_TRUE(cut) << "the photo after the clip is a cut";
        // The synchronous schedule goes on from there on the same painter.
        EXPECT_EQ(painter.paint(frames.front()).painting.size(), cv::Size(200, 150));
    }
}

TEST_F(GpuTest, StrokeCountStaysBounded) {
    testing::KnownMotionClip clip = testing::makeKnownMotionClip(testing::photoPath("building.jpg"), {320, 240}, 60,
                                                        testing::CameraPath{{2.0, 0.5}, 0.0, 0.1, {0, 0}, 1});
    std::vector<FrameResult> results;
    paintAll(ctx(), clip.frames, defaultParams(), &results);
    // Strokes fading out are on their way out: the strokes that stay settle (a carried frame admits births a
    // fresh painting skips, so they settle above the first frame's count, then stay), and all that are
    // drawn, fading ones included, stay within what fadeFrames of departures add.
    auto staying = [](const FrameResult& r) {
        return double(std::count_if(r.strokes.begin(), r.strokes.end(),
                                    [](const Stroke& s) { return s.change != StrokeChange::Retiring; }));
    };
    const double first = double(results.front().strokes.size());
    double settled = 0, late = 0, drawn = 0;
    for (size_t i = 0; i < results.size(); ++i) {
        double& most = i < 30 ? settled : late;
        most = std::max(most, staying(results[i]));
        drawn = std::max(drawn, double(results[i].strokes.size()));
    }
    EXPECT_LE(settled, 1.6 * first) << "strokes pile up: " << first << " -> " << settled;
    EXPECT_LE(late, 1.05 * settled) << "strokes keep piling up: " << settled << " -> " << late;
    EXPECT_LE(drawn, 1.7 * first) << "fading strokes pile up: " << first << " -> " << drawn;
    EXPECT_GE(staying(results.back()), 0.7 * first) << "strokes thin out";
}

TEST_F(GpuTest, ABlankFrameIsNotTrackedAndASceneChangeRepaints) {
    cv::Mat a = testing::loadPhoto("fruits.jpg", {320, 240}), grey(240, 320, CV_8UC3, cv::Scalar::all(128));
    cv::Mat other = testing::loadPhoto("baboon.jpg", {320, 240});
    FramePainter painter(ctx(), 320, 240, defaultParams());
    FrameResult r0 = painter.paint(a);
    FrameResult r1 = painter.paint(a);
    EXPECT_EQ(r1.event, FrameEvent::Tracked);
    FrameResult r2 = painter.paint(grey);  // a blank frame: no features
    EXPECT_NE(r2.event, FrameEvent::Tracked);
    FrameResult r3 = painter.paint(other);
    EXPECT_EQ(r3.event, FrameEvent::Cut) << toString(r3.event);
    uint32_t maxOldId = 0;
    for (const Stroke& s : r1.strokes) maxOldId = std::max(maxOldId, s.id);
    for (const Stroke& s : r3.strokes) EXPECT_GT(s.id, maxOldId) << "a stroke of the old scene survived the cut";
}

// Tracking lost while the scene stays (Chen 2011 §3.2.3): a frame blurred past recognition in a slow pan
// keeps every stroke where it was and is no cut; the next sharp frame is matched against the frame the
// anchors sit on, and they carry on to where the true motion took them. Blurred for three frames, the
// blurred frames track one another: tracking works again, but not with the anchors' frame, and the
// anchors are re-initialised: a fresh painting, still no cut.
class TrackingLoss : public GpuTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(TrackingLoss, AnchorsWaitThenResumeOrAreReinitialised) {
    const cv::Size size{320, 240};
    const testing::KnownMotionClip clip = testing::makeKnownMotionClip(
        testing::photoPath(GetParam()), size, 12, testing::CameraPath{{2.0, 1.0}, 0.0, 0.0, {0, 0}, 1});
    const auto blurred = [](const cv::Mat& f) {
        cv::Mat b;
        cv::GaussianBlur(f, b, cv::Size(0, 0), 8.0);
        return b;
    };
    std::vector<cv::Mat> once = clip.frames, thrice = clip.frames;
    once[5] = blurred(once[5]);
    for (size_t t = 5; t < 8; ++t) thrice[t] = blurred(thrice[t]);

    std::vector<FrameResult> r;
    paintAll(ctx(), once, defaultParams(), &r);
    for (size_t t = 1; t < r.size(); ++t)
        EXPECT_EQ(r[t].event, t == 5 ? FrameEvent::Lost : FrameEvent::Tracked) << "frame " << t << ": " << toString(r[t].event);
    // The blurred frame re-traces its strokes (some no longer fit it and fade), but moves no anchor.
    std::map<uint32_t, glm::vec2> before;
    for (const Stroke& s : r[4].strokes) before[s.id] = s.controlPoints[0];
    size_t carried = 0, moved = 0;
    for (const Stroke& s : r[5].strokes) {
        const auto it = before.find(s.id);
        if (it == before.end()) continue;
        ++carried;
        moved += glm::length(it->second - s.controlPoints[0]) > 1e-3f;
    }
    EXPECT_GE(double(carried), 0.8 * double(r[4].strokes.size()));
    EXPECT_EQ(moved, 0u) << "a lost frame moves no anchor";
    // From frame 4, where the anchors sat, to frame 6 by the true motion.
    const cv::Matx33d twoSteps = clip.toNext[5] * clip.toNext[4];
    std::vector<double> errors;
    for (const Stroke& s : r[6].strokes) {
        const auto it = before.find(s.id);
        if (it == before.end()) continue;
        const cv::Point2d truth = testing::applyHomography(twoSteps, {it->second.x, it->second.y});
        errors.push_back(std::hypot(s.controlPoints[0].x - truth.x, s.controlPoints[0].y - truth.y));
    }
    ASSERT_GT(errors.size(), r[4].strokes.size() / 2);
    EXPECT_LE(percentile(errors, 0.5), 0.5) << "the anchors resume from the frame they sat on";

    std::vector<FrameResult> r3;
    paintAll(ctx(), thrice, defaultParams(), &r3);
    EXPECT_EQ(r3[5].event, FrameEvent::Lost) << toString(r3[5].event);
    int reinitialised = 0;
    for (size_t t = 1; t < r3.size(); ++t) {
        EXPECT_NE(r3[t].event, FrameEvent::Cut) << "frame " << t;
        if (r3[t].event != FrameEvent::Reinitialised) continue;
        ++reinitialised;
        EXPECT_EQ(r3[t - 1].event, FrameEvent::Lost) << "frame " << t;
        uint32_t newest = 0;
        for (const Stroke& s : r3[t - 1].strokes) newest = std::max(newest, s.id);
        for (const Stroke& s : r3[t].strokes) ASSERT_GT(s.id, newest) << "frame " << t << ": a fresh painting";
    }
    EXPECT_GE(reinitialised, 1);
}

INSTANTIATE_TEST_SUITE_P(OpencvDoc, TrackingLoss, ::testing::Values("baboon.jpg", "fruits.jpg", "building.jpg"),
                         testing::photoName);

TEST_F(GpuTest, CoherenceOffRepaintsEveryFrame) {
    testing::KnownMotionClip clip = testing::makeKnownMotionClip(testing::photoPath("fruits.jpg"), {320, 240}, 3);
    PaintParams p = defaultParams();
    p.coherence.enabled = false;
    std::vector<FrameResult> results;
    paintAll(ctx(), clip.frames, p, &results);
    EXPECT_EQ(results[0].event, FrameEvent::First);
    EXPECT_EQ(results[1].event, FrameEvent::Repainted);
    EXPECT_EQ(results[2].event, FrameEvent::Repainted);
}

}  // namespace
}  // namespace impasto
