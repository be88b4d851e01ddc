#include "frame/frame_painter.hpp"

#include <algorithm>
#include <cstddef>

#include "base/error.hpp"
#include "frame/curly_stages.hpp"
#include "frame/gpu_frame.hpp"
#include "frame/impressionist_stages.hpp"
#include "paint/brushes.hpp"

namespace impasto {

std::unique_ptr<PaintStages> makePaintStages(const gpu::Context& ctx, const FrameInput& input,
                                             const PaintParams& params, uint32_t slots) {
    if (params.style == Style::Impressionist) return std::make_unique<ImpressionistStages>(ctx, input, params, slots);
    return std::make_unique<CurlyStages>(ctx, input, params, slots);
}

std::unique_ptr<StrokeRenderer> makeStrokeRenderer(const gpu::Context& ctx, const FrameInput& input,
                                                   const PaintParams& params, uint32_t slots, bool wide) {
    return std::make_unique<StrokeRenderer>(ctx, input.width(), input.height(),
                                            makeBrushAtlas(std::max(1, params.curly.brushCount), params.curly.userBrushes),
                                            params.curly.light, input.image(), slots, true, wide);
}

FramePainter::FramePainter(const gpu::Context& ctx, uint32_t width, uint32_t height, const PaintParams& params,
                           size_t cpuThreads, FrameDepth depth)
    : ctx_(ctx),
      params_(params),
      depth_(depth),
      pool_(cpuThreads),
      timer_(ctx, 32),
      paintTimer_(ctx, 32),
      input_(ctx, width, height, 1),
      stages_(makePaintStages(ctx, input_, params, 1)),
      renderer_(makeStrokeRenderer(ctx, input_, params, 1, depth == FrameDepth::Wide)),
      recorder_(ctx),
      paintRecorder_(ctx) {}

cv::Mat FramePainter::beginFrame(const cv::Mat& frame, bool liveColour) {
    grown_ = kNotGrowing;
    cv::Mat rgb8 = frame;
    if (depth_ == FrameDepth::Wide) {
        if (frame.type() != CV_32FC3) throw Error("internal error: a wide painter takes CV_32FC3 frames");
        if (liveColour) throw Error("internal error: live colours are sampled from the 8-bit frame image");
        // The analysis (tensor field, tracking, clipping, orientation) sees the frame at 8 bits, as it
        // would see an 8-bit file of it; the stroke colours keep the frame's depth.
        frame.convertTo(rgb8, CV_8U);
        stages_->setColours(frame);
    }
    // 1. The analysis on the GPU; the CPU tracks meanwhile.
    input_.upload(rgb8);
    stages_->preview(rgb8);
    VkCommandBuffer cmd = recorder_.begin();
    timer_.reset(cmd);
    input_.recordUpload(cmd, timer_);
    stages_->recordAnalysis(cmd, timer_, 0);
    recorder_.submit("tensor field");
    return rgb8;
}

const QuadBatch& FramePainter::strokesOf(const cv::Mat& rgb8, FrameResult& result) {
    stages_->beginCpu(rgb8, result);
    recorder_.wait("tensor field");
    collectGpuTimes(timer_, result);
    // 2. Strokes on the CPU.
    const QuadBatch& batch = stages_->finishCpu(rgb8, 0, result);
    lastBatch_ = &batch;
    for (size_t l = 0; l + 1 < batch.layerStart.size(); ++l)
        result.quadsPerLayer.push_back(batch.layerStart[l + 1] - batch.layerStart[l]);
    return batch;
}

FrameResult FramePainter::paint(const cv::Mat& frame, bool liveColour) {
    auto start = FrameClock::now();
    if (pending_) throw Error("internal error: paint() while an overlapped frame waits for finishOverlapped()");
    UsePool use(pool_);
    FrameResult result;
    const cv::Mat rgb8 = beginFrame(frame, liveColour);
    const QuadBatch& batch = strokesOf(rgb8, result);
    // 3. Painted on the GPU and read back.
    paintAndRead(recorder_, timer_, *renderer_, batch, params_.canvas, liveColour, result);
    result.totalMs = msSince(start);
    return result;
}

std::optional<FrameResult> FramePainter::paintOverlapped(const cv::Mat& frame) {
    auto start = FrameClock::now();
    UsePool use(pool_);
    FrameResult result;
    const cv::Mat rgb8 = beginFrame(frame, false);
    // Frame n - 1's quads go to the renderer before frame n's strokes refill the stages' batch; its
    // painting follows frame n's analysis on the queue, so the analysis is back first.
    if (pending_) submitPainting(paintRecorder_, paintTimer_, *renderer_, *lastBatch_, params_.canvas, false);
    strokesOf(rgb8, result);
    std::optional<FrameResult> done;
    if (pending_) {
        readPainting(paintRecorder_, paintTimer_, *renderer_, *pending_);
        done = std::move(pending_);
    }
    pending_ = std::move(result);
    carriedMs_ += msSince(start);
    if (done) {
        done->totalMs = carriedMs_;
        carriedMs_ = 0;
    }
    return done;
}

std::optional<FrameResult> FramePainter::finishOverlapped() {
    if (!pending_) return std::nullopt;
    auto start = FrameClock::now();
    std::optional<FrameResult> done = std::move(pending_);
    pending_.reset();
    paintAndRead(recorder_, timer_, *renderer_, *lastBatch_, params_.canvas, false, *done);
    done->totalMs = carriedMs_ + msSince(start);
    carriedMs_ = 0;
    return done;
}

cv::Mat FramePainter::paintPrefix(size_t quads) {
    if (!lastBatch_) throw Error("internal error: a prefix of a painting before any frame was painted");
    const QuadBatch& all = stages_->everyQuad();
    quads = std::min(quads, all.quads.size());
    grown_ = kNotGrowing;
    prefix_.kind = all.kind;
    prefix_.quads.assign(all.quads.begin(), all.quads.begin() + std::ptrdiff_t(quads));
    prefix_.layerStart.clear();
    for (uint32_t start : all.layerStart) prefix_.layerStart.push_back(std::min(start, uint32_t(quads)));
    prefix_.strokesPerLayer = all.strokesPerLayer;
    prefix_.wide = all.wide;
    prefix_.wideColours.assign(all.wideColours.begin(),
                               all.wideColours.begin() + std::ptrdiff_t(std::min(quads, all.wideColours.size())));
    FrameResult scratch;
    paintAndRead(recorder_, timer_, *renderer_, prefix_, params_.canvas, false, scratch);
    return scratch.painting;
}

cv::Mat FramePainter::growPrefix(size_t quads) {
    if (!lastBatch_) throw Error("internal error: a prefix of a painting before any frame was painted");
    const QuadBatch& all = stages_->everyQuad();
    quads = std::min(quads, all.quads.size());
    if (grown_ == kNotGrowing || quads < grown_) {
        renderer_->setQuads(all);
        grown_ = 0;
    }
    VkCommandBuffer cmd = recorder_.begin();
    timer_.reset(cmd);
    renderer_->recordRange(cmd, timer_, params_.canvas, uint32_t(grown_), uint32_t(quads));
    renderer_->recordReadback(cmd, timer_);
    recorder_.submitAndWait("painting");
    grown_ = quads;
    return renderer_->readback();
}

double FramePainter::rawDrawMs() {
    grown_ = kNotGrowing;
    return impasto::rawDrawMs(recorder_, timer_, *renderer_, params_.canvas);
}

double FramePainter::maskDrawMs() {
    if (params_.style != Style::Curly) return 0;
    grown_ = kNotGrowing;
    return diagnosticDrawMs(recorder_, timer_, *renderer_, params_.canvas, DiagnosticDraw::MaskOnly);
}

std::unique_ptr<FramePainter> makeFramePainter(const gpu::Context& ctx, uint32_t width, uint32_t height,
                                               const PaintParams& params, size_t cpuThreads, FrameDepth depth) {
    return std::make_unique<FramePainter>(ctx, width, height, params, cpuThreads, depth);
}

}  // namespace impasto
