// The impressionist style on video (Litwinowicz 1997 §3.C) on real content, on the real driver: stroke
// centres ride the known motion and survive, the painting is steadier than painting each frame anew, a
// noisy still stays still, and over a 100-frame clip with motion no frame shows the canvas and the stroke
// count stays bounded.
#include <algorithm>
#include <cstdio>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "config/config.hpp"
#include "eval/image_metrics.hpp"
#include "eval/temporal_error.hpp"
#include "frame/frame_painter.hpp"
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

// Paints every frame; keeps each frame's strokes (centre and id) when `strokes` is given.
std::vector<cv::Mat> paintAll(gpu::Context& ctx, const std::vector<cv::Mat>& frames, const PaintParams& p,
                              std::vector<std::vector<ImpressionistStroke>>* strokes = nullptr,
                              std::vector<FrameResult>* results = nullptr) {
    PaintParams impressionist = p;
    impressionist.style = Style::Impressionist;
    FramePainter painter(ctx, uint32_t(frames[0].cols), uint32_t(frames[0].rows), impressionist);
    std::vector<cv::Mat> out;
    for (const cv::Mat& f : frames) {
        FrameResult r = painter.paint(f);
        out.push_back(rgbOf(r));
        if (strokes) strokes->push_back(*r.impressionist);
        if (results) {
            r.painting.release();
            r.impressionist.reset();
            results->push_back(std::move(r));
        }
    }
    return out;
}

double percentile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

// Pixels exactly the canvas colour: no stroke covered them (the test content has no pure magenta).
size_t canvasPixels(const cv::Mat& rgb, cv::Vec3b canvas) {
    size_t n = 0;
    for (int y = 0; y < rgb.rows; ++y)
        for (int x = 0; x < rgb.cols; ++x) n += rgb.at<cv::Vec3b>(y, x) == canvas;
    return n;
}

PaintParams impressionist() { return presetParams("impressionist"); }

TEST_F(GpuTest, ImpressionistCentresRideTheKnownMotionAndSurvive) {
    const cv::Size size{640, 480};
    testing::KnownMotionClip clip = testing::makeKnownMotionClip(testing::photoPath("fruits.jpg"), size, 20);
    std::vector<std::vector<ImpressionistStroke>> strokes;
    std::vector<FrameResult> results;
    std::vector<cv::Mat> on = paintAll(ctx(), clip.frames, impressionist(), &strokes, &results);
    EXPECT_EQ(strokes.front().size(), 76800u) << "§3.A: a stroke every 2 px at 640x480";
    for (size_t t = 1; t < results.size(); ++t) EXPECT_EQ(results[t].event, FrameEvent::Tracked) << "frame " << t;

    // Against the true homographies: where each centre went, and which strokes still in view live on.
    std::vector<double> errors;
    long inView = 0, survived = 0;
    for (size_t t = 0; t + 1 < strokes.size(); ++t) {
        std::map<uint32_t, glm::vec2> next;
        for (const auto& s : strokes[t + 1]) next[s.id] = s.centre;
        for (const auto& s : strokes[t]) {
            const cv::Point2d truth = testing::applyHomography(clip.toNext[t], {s.centre.x, s.centre.y});
            if (truth.x < 0 || truth.y < 0 || truth.x >= size.width || truth.y >= size.height) continue;
            ++inView;
            const auto it = next.find(s.id);
            if (it == next.end()) continue;
            ++survived;
            errors.push_back(std::hypot(it->second.x - truth.x, it->second.y - truth.y));
        }
    }
    const double median = percentile(errors, 0.5), p90 = percentile(errors, 0.9);
    const double survival = double(survived) / double(std::max(1L, inView));
    EXPECT_LE(median, 0.5);
    EXPECT_LE(p90, 2.0);
    EXPECT_GE(survival, 0.97);

    PaintParams off = impressionist();
    off.coherence.enabled = false;
    const TemporalError eOn = temporalWarpingError(clip.frames, on);
    const TemporalError eOff = temporalWarpingError(clip.frames, paintAll(ctx(), clip.frames, off));
    EXPECT_LE(eOn.error, 0.5 * eOff.error) << "on " << eOn.error << " off " << eOff.error;
    std::printf("impressionist known motion 640x480: centre error median %.3f px, p90 %.3f px, survival %.4f; "
                "warping error on %.5f off %.5f (ratio %.3f) floor %.5f\n",
                median, p90, survival, eOn.error, eOff.error, eOn.error / eOff.error, eOn.inputFloor);
}

// New strokes fade in over impressionist.fadeFrames instead of popping, as curly strokes do: a stroke born
// on frame t is painted at (k + 1) / (F + 1) of its opacity on frame t + k, and whole from t + F on.
TEST_F(GpuTest, ImpressionistNewStrokesFadeIn) {
    const cv::Size size{160, 120};
    const testing::KnownMotionClip clip = testing::makeKnownMotionClip(testing::photoPath("fruits.jpg"), size, 6);
    for (const int fade : {3, 0}) {
        PaintParams p = impressionist();
        p.impressionist.fadeFrames = fade;
        std::vector<std::vector<ImpressionistStroke>> strokes;
        paintAll(ctx(), clip.frames, p, &strokes);
        uint32_t firstBorn = 0;
        for (const auto& s : strokes[0]) {
            EXPECT_EQ(s.opacity, 1.f) << "the first frame is painted whole";
            firstBorn = std::max(firstBorn, s.id + 1);
        }
        std::map<uint32_t, float> born;  // the strokes born on frame 1
        for (const auto& s : strokes[1])
            if (s.id >= firstBorn) born[s.id] = s.opacity;
        ASSERT_GT(born.size(), 10u) << "the camera's walk opens room for new strokes";
        for (int k = 0; k < 5; ++k) {
            const float expected = fade == 0 ? 1.f : std::min(1.f, float(k + 1) / float(fade + 1));
            int seen = 0;
            for (const auto& s : strokes[size_t(1 + k)])
                if (born.count(s.id)) {
                    EXPECT_FLOAT_EQ(s.opacity, expected) << "fade " << fade << ", frame " << 1 + k << ", stroke " << s.id;
                    ++seen;
                }
            EXPECT_GT(seen, 0);
        }
    }
}

TEST_F(GpuTest, ImpressionistNoisyStillStaysStill) {
    const cv::Mat photo = testing::loadPhoto("fruits.jpg", {640, 480});
    const std::vector<cv::Mat> frames = testing::stillWithNoise(photo, 12, 3.0);
    const std::vector<cv::Mat> out = paintAll(ctx(), frames, impressionist());
    double worst = 0, sum = 0;
    for (size_t t = 1; t < out.size(); ++t) {
        const double mad = meanAbsoluteDifference(out[t - 1], out[t]);
        worst = std::max(worst, mad);
        sum += mad;
    }
    const double mean = sum / double(out.size() - 1);
    EXPECT_LE(mean, 1.0) << "mean absolute change between consecutive frames (0-255)";
    std::printf("impressionist still + sigma 3 noise: mean change %.3f, worst %.3f (input itself %.3f)\n", mean, worst,
                meanAbsoluteDifference(frames[0], frames[1]));
}

// 100 frames of people walking past a static camera (vtest.avi), then a fast camera move over a photo:
// the canvas never shows, and the count neither piles up nor thins out.
TEST_F(GpuTest, ImpressionistHundredFramesNoHolesBoundedCount) {
    const cv::Size size{320, 240};
    std::vector<cv::Mat> frames = testing::readClip(testing::photoPath("vtest.avi"), 88, size);
    ASSERT_EQ(frames.size(), 88u);
    const testing::KnownMotionClip fast = testing::makeKnownMotionClip(
        testing::photoPath("baboon.jpg"), size, 12, testing::CameraPath{{9.0, -6.0}, 0.02, 1.0, {0, 0}, 1});
    frames.insert(frames.end(), fast.frames.begin(), fast.frames.end());
    PaintParams p = impressionist();
    p.canvas = {1, 0, 1};
    std::vector<std::vector<ImpressionistStroke>> strokes;
    std::vector<FrameResult> results;
    const std::vector<cv::Mat> out = paintAll(ctx(), frames, p, &strokes, &results);
    const size_t first = strokes.front().size();
    size_t most = 0, least = first;
    for (size_t t = 0; t < out.size(); ++t) {
        EXPECT_EQ(canvasPixels(out[t], {255, 0, 255}), 0u) << "frame " << t << " (" << toString(results[t].event) << ")";
        most = std::max(most, strokes[t].size());
        least = std::min(least, strokes[t].size());
        if (t % 10 == 0 || t + 1 == out.size())
            std::printf("frame %3zu: %zu strokes (+%d -%d, %d left the frame)\n", t, strokes[t].size(),
                        results[t].plan.bornStrokes, results[t].plan.retiredDensity, results[t].plan.retiredOutOfFrame);
    }
    EXPECT_EQ(first, 19200u);
    EXPECT_LE(double(most), 2.0 * double(first)) << "strokes pile up: " << first << " -> " << most;
    EXPECT_GE(double(least), 0.95 * double(first)) << "strokes thin out: " << first << " -> " << least;
}

}  // namespace
}  // namespace impasto
