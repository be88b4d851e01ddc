// One frame through the curly pipeline (Chen 2011 §3): tensor field on the GPU, stroke planning on
// the CPU, the stroke pass on the GPU. Created once per frame size; reused frame after frame.
#pragma once

#include <cstdint>
#include <memory>

#include <opencv2/core/mat.hpp>

#include "field/gpu_tensor_field.hpp"
#include "frame/frame_result.hpp"
#include "gpu/commands.hpp"
#include "gpu/context.hpp"
#include "gpu/timestamps.hpp"
#include "impasto/params.hpp"
#include "paint/stroke_renderer.hpp"

namespace impasto {

class CurlyPainter {
public:
    CurlyPainter(const gpu::Context& ctx, uint32_t width, uint32_t height, const PaintParams& params);

    // rgb8: CV_8UC3 RGB of the painter's size.
    FrameResult paint(const cv::Mat& rgb8);

private:
    const gpu::Context& ctx_;
    uint32_t width_, height_;
    PaintParams params_;
    gpu::CommandRecorder recorder_;
    gpu::GpuTimer timer_;
    GpuTensorField field_;
    StrokeRenderer renderer_;
};

}  // namespace impasto
