// One style's work on a frame, cut where the GPU hands over to the CPU and back, so that two hosts
// drive the same code: the own-device painter (FramePainter: the CLI, the benchmark, the tests) and
// a host engine's command buffers (impasto::PostProcess). A frame goes
//   FrameInput fills the frame -> [preview] -> recordAnalysis -> (submit) beginCpu -> (the slot's fence)
//   finishCpu -> StrokeRenderer draws the quads
// and each frame in flight ("slot") has its own readback buffers.
#pragma once

#include <cstdint>
#include <memory>

#include <opencv2/core/mat.hpp>
#include <vulkan/vulkan.h>

#include "base/params.hpp"
#include "frame/frame_input.hpp"
#include "frame/frame_result.hpp"
#include "gpu/context.hpp"
#include "gpu/timestamps.hpp"
#include "paint/stroke_quads.hpp"
#include "paint/stroke_renderer.hpp"

namespace impasto {

class PaintStages {
public:
    virtual ~PaintStages() = default;
    // The frame's pixels (CV_8UC3 RGB), from a caller that holds them before recordAnalysis (a host
    // engine's frame is on the GPU until then): what the analysis can take from the CPU's side.
    virtual void preview(const cv::Mat& rgb8) { (void)rgb8; }
    // Records the GPU analysis (tensor field, edges) of the frame in the FrameInput's buffer, read back
    // into the slot's buffers.
    virtual void recordAnalysis(VkCommandBuffer cmd, gpu::GpuTimer& timer, uint32_t slot) = 0;
    // The CPU work that needs only the frame's pixels (CV_8UC3 RGB) and the frame before: feature
    // tracking and the anchor warp, optical flow. It may run while the GPU analyses. Sets
    // result.index, the stage names and their CPU times.
    virtual void beginCpu(const cv::Mat& rgb8, FrameResult& result) = 0;
    // After the slot's analysis has finished: this frame's strokes, as quads for the stroke pass (the
    // stages' own batch, refilled each frame so its storage is reused: valid until the next call).
    virtual const QuadBatch& finishCpu(const cv::Mat& rgb8, uint32_t slot, FrameResult& result) = 0;
    // The last finishCpu's quads of every stroke, in painting order, for a time-lapse of the painting
    // being made: finishCpu's batch may leave out strokes that later ones cover entirely, which paint
    // nothing in the finished painting but do on the way to it.
    virtual const QuadBatch& everyQuad() const = 0;
    // The next frame starts a new painting (as after a scene cut).
    virtual void reset() = 0;
    // The frame at more than 8 bits, for the next finishCpus' stroke colours (CV_32FC3 RGB on 0..255,
    // above 255 where it holds more than white; the quads then carry wideColours); empty: the 8-bit
    // frame's colours, as the analysis sees them.
    void setColours(const cv::Mat& colours) { colours_ = colours; }

protected:
    cv::Mat colours_;
};

// The stages of params.style for frames of the input's size.
std::unique_ptr<PaintStages> makePaintStages(const gpu::Context& ctx, const FrameInput& input,
                                             const PaintParams& params, uint32_t slots);

// The stroke pass for params (its brushes and light), sampling live colours from the input's image;
// wide: on a canvas of more than 8 bits, from the quads' full-depth colours (StrokeRenderer).
std::unique_ptr<StrokeRenderer> makeStrokeRenderer(const gpu::Context& ctx, const FrameInput& input,
                                                   const PaintParams& params, uint32_t slots, bool wide = false);

}  // namespace impasto
