// Frames through the curly pipeline (Chen 2011 §3): tensor field on the GPU, feature tracking,
// anchor warping and stroke tracing on the CPU, the stroke pass on the GPU; and what carries over
// from one frame to the next. Created once per frame size; a still is a video of one frame.
#pragma once

#include <cstdint>
#include <memory>

#include <opencv2/core/mat.hpp>

#include "field/gpu_tensor_field.hpp"
#include "frame/frame_painter.hpp"
#include "frame/frame_result.hpp"
#include "gpu/commands.hpp"
#include "gpu/context.hpp"
#include "gpu/timestamps.hpp"
#include "impasto/params.hpp"
#include "paint/stroke_renderer.hpp"
#include "strokes/curly_evolution.hpp"
#include "track/feature_tracker.hpp"

namespace impasto {

class CurlyPainter : public FramePainter {
public:
    CurlyPainter(const gpu::Context& ctx, uint32_t width, uint32_t height, const PaintParams& params);

    // The next frame (CV_8UC3 RGB of the painter's size). The first frame, and every frame with
    // coherence off, is painted from scratch; later ones carry the strokes over.
    FrameResult paint(const cv::Mat& rgb8) override;
    // The next paint() starts a new painting (as after a scene cut).
    void reset() override;
    double rawDrawMs() override;

private:
    const gpu::Context& ctx_;
    uint32_t width_, height_;
    PaintParams params_;
    gpu::CommandRecorder recorder_;
    gpu::GpuTimer timer_;
    GpuTensorField field_;
    StrokeRenderer renderer_;
    FeatureTracker tracker_;
    CurlyStrokeSet strokes_;
    int frameIndex_ = 0;
    bool fresh_ = true;
    cv::Mat lastTrackedHistogram_;
};

}  // namespace impasto
