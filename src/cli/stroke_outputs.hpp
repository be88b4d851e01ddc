// What `impasto paint` writes from the strokes beside the painting: --svg (a still's strokes),
// --svg-dir (every frame's) and --timelapse (a still's painting being made).
#pragma once

#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/core/mat.hpp>

#include "base/params.hpp"
#include "cli/paint_command.hpp"
#include "frame/frame_painter.hpp"
#include "frame/frame_result.hpp"

namespace impasto::cli {

void addStrokeOutputOptions(CLI::App& cmd, PaintOptions& o);
// Before any work: UsageError for an option that does not fit the output (clip: the output is a clip),
// Error for a target that cannot be written.
void checkStrokeOutputs(const PaintOptions& o, bool clip);

class StrokeOutputs {
public:
    StrokeOutputs(const PaintOptions& o, const PaintParams& params) : o_(o), params_(params) {}
    // Each painted frame, numbered as the output's files are.
    void frame(int number, const cv::Mat& rgb, const FrameResult& result);
    // After the painting is written: the still's SVG and time-lapse (still: its RGB painting).
    void finish(FramePainter& painter, const cv::Mat& still, int painted);

private:
    const PaintOptions& o_;
    const PaintParams& params_;
    std::string stillSvg_;
};

}  // namespace impasto::cli
