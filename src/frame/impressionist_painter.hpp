// Frames through the impressionist style (Litwinowicz 1997): blur + Sobel on the GPU for clipping,
// a wider blur whose near-zero gradients the tensor pull-push pyramid fills for orientation; dense
// optical flow, Delaunay add/delete and per-stroke shading on the CPU; one quad per stroke on the GPU.
#pragma once

#include <cstdint>

#include <opencv2/core/mat.hpp>

#include "field/gpu_tensor_field.hpp"
#include "frame/frame_painter.hpp"
#include "gpu/commands.hpp"
#include "gpu/timestamps.hpp"
#include "paint/stroke_renderer.hpp"
#include "strokes/impressionist_coherence.hpp"

namespace impasto {

class ImpressionistPainter : public FramePainter {
public:
    ImpressionistPainter(const gpu::Context& ctx, uint32_t width, uint32_t height, const PaintParams& params);

    FrameResult paint(const cv::Mat& rgb8) override;
    void reset() override;
    double rawDrawMs() override;

private:
    cv::Mat directionsFromPyramid(const TensorPyramid& pyramid) const;

    const gpu::Context& ctx_;
    uint32_t width_, height_;
    PaintParams params_;
    gpu::CommandRecorder recorder_;
    gpu::GpuTimer timer_;
    GpuTensorField clipField_, orientField_;
    StrokeRenderer renderer_;
    ImpressionistStrokeSet strokes_;
    cv::Mat previousGrey_, lastHistogram_;
    int frameIndex_ = 0;
    bool fresh_ = true;
};

}  // namespace impasto
