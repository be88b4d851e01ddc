// What the command line, the benchmark and the tests drive: frames in, paintings out, whatever the
// style, on Impasto's own device. A still image is a video of one frame. This is one of the two
// hosts of PaintStages (the other is impasto::PostProcess, inside a host engine): it runs the
// synchronous schedule, submitting and waiting itself.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>

#include <opencv2/core/mat.hpp>

#include "base/params.hpp"
#include "frame/frame_input.hpp"
#include "frame/frame_result.hpp"
#include "frame/paint_stages.hpp"
#include "gpu/commands.hpp"
#include "gpu/context.hpp"
#include "gpu/timestamps.hpp"
#include "paint/stroke_renderer.hpp"
#include "strokes/parallel_tasks.hpp"

namespace impasto {

// The depth of a painter's frames and paintings. Eight: CV_8UC3 frames in, CV_8UC4 paintings out.
// Wide: CV_32FC3 frames on 0..255 (sRGB-encoded, above 255 where the frame holds more than white: a
// 16-bit or float image) in, CV_32FC4 paintings in 0..1 (above 1 likewise) out, from a half-float canvas.
enum class FrameDepth { Eight, Wide };

class FramePainter {
public:
    // Frames of width x height in params.style; the CPU stages on `cpuThreads` threads, the caller's
    // included (0 = the cores, at most 8; the paintings are the same on any number).
    FramePainter(const gpu::Context& ctx, uint32_t width, uint32_t height, const PaintParams& params,
                 size_t cpuThreads = 0, FrameDepth depth = FrameDepth::Eight);

    // The next frame (of the painter's size and depth). liveColour (8-bit only): stroke colours sampled
    // on the GPU, as a host engine's pipelined mode paints them, instead of the CPU's.
    FrameResult paint(const cv::Mat& frame, bool liveColour = false);
    // The clip schedule: frame n's CPU stages run while the GPU paints frame n - 1, so a frame costs
    // about the larger of the two instead of their sum. Takes frame n and returns frame n - 1's result
    // (nothing for the first frame); finishOverlapped() returns the last frame's. The paintings are
    // paint()'s, frame for frame. A result's totalMs is the wall time of the calls that made it since
    // the last result, so the totals add up to the clip's time. 8-bit and CPU-sampled colours only.
    std::optional<FrameResult> paintOverlapped(const cv::Mat& frame);
    std::optional<FrameResult> finishOverlapped();
    // The next paint() starts a new painting (as after a scene cut).
    void reset() { stages_->reset(); }
    // The driver's own limit for the last frame: its quads drawn again with a flat shader, in GPU
    // ms. Changes nothing the next paint() sees.
    double rawDrawMs();
    // The cheapest textured brush for the last frame's curly quads: the same quads with the
    // brush mask alone, no relief or light, in GPU ms; 0 for the impressionist style.
    double maskDrawMs();
    // The last frame's painting with only its first `quads` quads drawn, in painting order (layer by
    // layer, each stroke from its start to its end, hidden strokes too), by the same stroke pass: a
    // time-lapse of the painting being made. CV_8UC4 RGBA (wide: CV_32FC4). The next paint() is as if
    // this had not been called.
    cv::Mat paintPrefix(size_t quads);
    // The same painting, grown: called with a rising number of quads, each call draws only the quads
    // added since the last onto the canvas as that call left it, and reads it back (a smaller number, or
    // any other draw in between, starts again from a cleared canvas). The pixels are paintPrefix's.
    cv::Mat growPrefix(size_t quads);
    // How many quads the last frame's painting order holds, every stroke's (paintPrefix's whole; the
    // painting itself may have left out strokes that later ones hide).
    size_t lastQuadCount() const { return lastBatch_ ? stages_->everyQuad().quads.size() : 0; }

private:
    // Uploads the frame and submits its analysis to the recorder, without waiting for it. Returns the
    // 8-bit frame the analysis sees.
    cv::Mat beginFrame(const cv::Mat& frame, bool liveColour);
    // The CPU stages that need only the pixels while the analysis runs, then, once it is back, the
    // strokes: the batch the stroke pass draws.
    const QuadBatch& strokesOf(const cv::Mat& rgb8, FrameResult& result);

    const gpu::Context& ctx_;
    PaintParams params_;
    FrameDepth depth_;
    WorkerPool pool_;
    gpu::GpuTimer timer_;
    gpu::GpuTimer paintTimer_;  // the overlapped schedule's painting, in flight beside the analysis
    std::optional<FrameResult> pending_;  // strokes made, painting not yet drawn
    double carriedMs_ = 0;                // calls since the last result, for its totalMs
    FrameInput input_;
    std::unique_ptr<PaintStages> stages_;
    std::unique_ptr<StrokeRenderer> renderer_;
    const QuadBatch* lastBatch_ = nullptr;  // the stages' batch of the last frame (valid until the next)
    QuadBatch prefix_;
    // How many of the last frame's quads growPrefix() has drawn onto the canvas; none while the
    // canvas or the renderer's quads hold anything else.
    static constexpr size_t kNotGrowing = SIZE_MAX;
    size_t grown_ = kNotGrowing;
    // Declared last, so destroyed first: each waits for its submission (say, an analysis in flight
    // when the painting's submission failed) before what the commands use goes.
    gpu::CommandRecorder recorder_;
    gpu::CommandRecorder paintRecorder_;  // the overlapped schedule's painting
};

// The painter of params.style for frames of width x height.
std::unique_ptr<FramePainter> makeFramePainter(const gpu::Context& ctx, uint32_t width, uint32_t height,
                                               const PaintParams& params, size_t cpuThreads = 0,
                                               FrameDepth depth = FrameDepth::Eight);

}  // namespace impasto
