#include "cli/stroke_outputs.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_sink.hpp"
#include "io/stroke_svg.hpp"
#include "io/video_io.hpp"

namespace impasto::cli {

namespace fs = std::filesystem;

void addStrokeOutputOptions(CLI::App& cmd, PaintOptions& o) {
    cmd.add_option("--svg", o.svg,
                   "Write a still's strokes to FILE.svg as paths in painting order, a group per layer (curly: "
                   "the B-splines as cubic Beziers; impressionist: the clipped segments)");
    cmd.add_option("--svg-dir", o.svgDir, "Write every frame's strokes to DIR/strokes_00000.svg ...");
    cmd.add_option("--timelapse", o.timelapse,
                   "Film a still's painting being made, layer by layer and stroke by stroke, to FILE.mp4 "
                   "(30 fps, ending on the painting held for a second; a wide still at 8 bits)");
    cmd.add_option("--timelapse-seconds", o.timelapseSeconds, "How long the painting takes in --timelapse")
        ->capture_default_str();
}

void checkStrokeOutputs(const PaintOptions& o, bool clip) {
    if (!o.svg.empty()) {
        if (clip) throw UsageError("--svg writes a still's strokes: for a clip use --svg-dir DIR (one file per frame)");
        if (fs::path(o.svg).extension() != ".svg") throw UsageError("--svg '" + o.svg + "': expected a .svg file name");
        checkWritableTarget(o.svg);
    }
    if (!o.svgDir.empty()) prepareOutputFolder(o.svgDir, "--svg-dir");
    if (!o.timelapse.empty()) {
        if (clip) throw UsageError("--timelapse is for a still: it films one painting being made");
        if (!isVideoPath(o.timelapse)) throw UsageError("--timelapse '" + o.timelapse + "': expected a video file (.mp4 ...)");
        if (!(o.timelapseSeconds > 0 && o.timelapseSeconds <= 3600))
            throw UsageError("invalid --timelapse-seconds: expected seconds in (0, 3600]");
        checkVideoOutputPath(o.timelapse);
    }
}

void StrokeOutputs::frame(int number, const cv::Mat& rgb, const FrameResult& result) {
    if (o_.svg.empty() && o_.svgDir.empty()) return;
    const std::string svg =
        result.impressionist ? impressionistSvg(rgb.cols, rgb.rows, params_.canvas, *result.impressionist, params_.impressionist)
                             : curlySvg(rgb.cols, rgb.rows, params_.canvas, result.strokes, params_.curly.layers);
    if (!o_.svgDir.empty()) writeTextAtomic(strokeSvgPath(o_.svgDir, number), svg);
    if (!o_.svg.empty()) stillSvg_ = svg;
}

void StrokeOutputs::finish(FramePainter& painter, const cv::Mat& still, int painted) {
    if (!o_.svg.empty()) writeTextAtomic(o_.svg, stillSvg_);
    if (o_.timelapse.empty() || painted != 1) return;
    // The painting being made: every frame a longer prefix of the still's quads in painting order, drawn
    // by the stroke pass itself (each frame's new quads onto the last frame's canvas), then the finished
    // painting for a second.
    constexpr double kFps = 30;
    VideoInfo info;
    info.width = still.cols;
    info.height = still.rows;
    info.fps = kFps;
    std::unique_ptr<FrameSink> sink = FrameSink::create(o_.timelapse, info);
    const size_t quads = painter.lastQuadCount();
    const int frames = std::max(1, int(std::lround(o_.timelapseSeconds * kFps)));
    // A wide painting (floats in 0..1) is filmed at the video's 8 bits, its highlights above white clipped.
    const auto eightBit = [](const cv::Mat& m) {
        if (m.depth() == CV_8U) return m;
        cv::Mat out;
        m.convertTo(out, CV_8U, 255.0);
        return out;
    };
    cv::Mat rgb;
    for (int k = 1; k <= frames; ++k) {
        cv::cvtColor(painter.growPrefix(size_t(std::llround(double(quads) * k / frames))), rgb, cv::COLOR_RGBA2RGB);
        sink->write(eightBit(rgb));
    }
    const cv::Mat held = eightBit(still);
    for (int k = 0; k < int(kFps); ++k) sink->write(held);
    sink->finish();
}

}  // namespace impasto::cli
