#include "frame/curly_stages.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "frame/compute_side.hpp"
#include "frame/gpu_frame.hpp"
#include "gpu/context.hpp"
#include "frame/scene_cut.hpp"
#include "strokes/anchor_warp.hpp"
#include "strokes/parallel_tasks.hpp"

namespace impasto {
namespace {

std::vector<uint32_t> layerCells(const CurlyParams& p) {
    std::vector<uint32_t> cells;
    for (const LayerParams& l : p.layers) cells.push_back(uint32_t(std::max(1.f, std::round(l.cellPx))));
    return cells;
}

// Only the KLT tracker takes its corners a frame late, and only a coherent painting tracks at all.
CornerSource cornerSource(const gpu::Context& ctx, const PaintParams& params) {
    return onGpu(ctx, params.tracker.harrisOn) && params.tracker.kind == TrackerKind::Klt && params.coherence.enabled
               ? CornerSource::Given
               : CornerSource::Detect;
}

}  // namespace

const char* toString(FrameEvent e) {
    switch (e) {
        case FrameEvent::First: return "first";
        case FrameEvent::Tracked: return "tracked";
        case FrameEvent::Lost: return "lost";
        case FrameEvent::Cut: return "cut";
        case FrameEvent::Repainted: return "repainted";
        case FrameEvent::Reinitialised: return "reinitialised";
    }
    return "?";
}

CurlyStages::CurlyStages(const gpu::Context& ctx, const FrameInput& input, const PaintParams& params, uint32_t slots)
    : params_(params),
      tracker_(params.tracker, cornerSource(ctx, params)),
      strokes_(params.curly, params.coherence, params.seed),
      cpuDevice_(ctx.properties().deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU),
      referencesRecorded_(std::max(1u, slots), false) {
    if (onGpu(ctx, params.curly.fieldOn))
        gpuField_.emplace(ctx, input.buffer(), input.width(), input.height(), params.curly.field,
                          layerCells(params.curly), FieldOutputs::Pyramid, slots);
    else
        hostField_.emplace(input.width(), input.height(), params.curly.field, FieldOutputs::Pyramid,
                           layerCells(params.curly));
    if (onGpu(ctx, params.curly.referencesOn))
        gpuReferences_.emplace(ctx, input.buffer(), input.width(), input.height(), referenceSigmas(params.curly), slots);
    if (tracker_.cornerSource() == CornerSource::Given)
        harris_.emplace(ctx, input.buffer(), input.width(), input.height(), slots);
}

CurlyStages::ReferenceMaker CurlyStages::referenceMaker() const {
    // Colours of more than 8 bits are blurred as floats, on the CPU.
    if (gpuReferences_ && colours_.empty()) return ReferenceMaker::Gpu;
    // On a CPU driver the tensor field is computed on the cores while the CPU tracks, and the blurs
    // would only take cores from it; there the tracing makes them, as it does without a GPU.
    return cpuDevice_ ? ReferenceMaker::Tracer : ReferenceMaker::BesideTracking;
}

void CurlyStages::reset() {
    fresh_ = true;
    tracker_.reset();
    lastTrackedHistogram_ = cv::Mat();
}

void CurlyStages::recordAnalysis(VkCommandBuffer cmd, gpu::GpuTimer& timer, uint32_t slot) {
    if (gpuField_) gpuField_->record(cmd, timer, slot);
    const bool gpu = referenceMaker() == ReferenceMaker::Gpu;
    if (gpu) gpuReferences_->record(cmd, timer, slot);
    referencesRecorded_.at(slot) = gpu;
    if (harris_) harris_->record(cmd, timer, slot);
}

void CurlyStages::takeCorners(uint32_t slot, FrameResult& result) {
    if (!harris_) return;
    // Selecting them is the tracking's work, done here because the response is here.
    const auto t0 = FrameClock::now();
    matches_.currentCorners = tracker_.setCorners(harris_->response(slot));
    result.stagesMs[Stage::Tracking] += msSince(t0);
}

FrameClock::time_point trackFrame(FeatureTracker& tracker, CurlyStrokeSet& strokes, const cv::Mat& rgb8,
                                  const cv::Mat& colours, bool prepareReferences, bool coherent, int minMatches,
                                  FeatureMatches& matches, cv::Mat& histogram, const std::function<void()>& beside) {
    matches = {};
    histogram.release();
    // The tasks in the order they start; on one thread `beside` goes last, so the others' end is theirs.
    enum Task { Track, Beside, References, Histogram };
    const bool alone = workerCount(4, 1) == 1;
    const std::array<Task, 4> order = alone ? std::array{Track, References, Histogram, Beside}
                                            : std::array{Track, Beside, References, Histogram};
    std::array<FrameClock::time_point, 4> ends;
    forEachTask(4, 2, [&](size_t i) {
        switch (order[i]) {
        case Track:
            if (coherent) {
                cv::Mat grey;
                cv::cvtColor(rgb8, grey, cv::COLOR_RGB2GRAY);
                matches = tracker.track(grey, minMatches);
            }
            break;
        case Beside:
            if (beside) beside();
            break;
        case References:
            if (prepareReferences) strokes.prepareReferences(colours.empty() ? rgb8 : colours);
            break;
        case Histogram:
            if (coherent) histogram = SceneCutDetector::histogram(rgb8);
            break;
        }
        ends[i] = FrameClock::now();
    });
    FrameClock::time_point done = FrameClock::time_point::min();
    for (size_t i = 0; i < order.size(); ++i)
        if (order[i] != Beside) done = std::max(done, ends[i]);
    return done;
}

std::function<void()> hostFieldTask(HostTensorField& field, const cv::Mat& rgb8, double& ms) {
    return [&field, &rgb8, &ms] {
        const auto t0 = FrameClock::now();
        field.compute(fieldLuminance(rgb8));
        ms = msSince(t0);
    };
}

void CurlyStages::beginCpu(const cv::Mat& rgb8, FrameResult& result) {
    result.index = frameIndex_;
    result.stagesMs = {{Stage::TensorField, 0}, {Stage::Tracking, 0}, {Stage::Warping, 0},
                       {Stage::Tracing, 0},     {Stage::Painting, 0}, {Stage::Readback, 0}};
    auto t0 = FrameClock::now();
    const bool coherent = params_.coherence.enabled;
    // The host's field is timed on its own, and the tracking until all that runs beside it but the
    // field is done.
    double fieldMs = 0;
    const auto tracked =
        trackFrame(tracker_, strokes_, rgb8, colours_, referenceMaker() == ReferenceMaker::BesideTracking, coherent,
                   params_.coherence.minMatches, matches_, histogram_,
                   hostField_ ? hostFieldTask(*hostField_, rgb8, fieldMs) : std::function<void()>());
    result.matches = int(matches_.current.size());
    result.stagesMs[Stage::TensorField] += fieldMs;
    result.stagesMs[Stage::Tracking] += msBetween(t0, tracked);

    // From scratch, or carried over (Chen 2011 §3.2-3.4): known before the tensor field is, so the
    // anchors move while the GPU still works on it.
    const bool cut = !fresh_ && coherent &&
                     SceneCutDetector::distance(histogram_, lastTrackedHistogram_) > params_.coherence.cutThreshold;
    const bool fewMatches = !fresh_ && coherent && !cut && result.matches < params_.coherence.minMatches;
    // §3.2.3: once tracking works again (frame to frame) but finds too few matches with the frame the
    // anchors sit on, the anchors are re-initialised.
    const bool regained = fewMatches && matches_.matchesWithPrevious >= params_.coherence.minMatches;
    lost_ = fewMatches && !regained;
    restart_ = fresh_ || !coherent || cut || regained;
    // A fresh painting's anchors sit on this frame: it is the one the next is matched against.
    if (restart_) tracker_.dropReference();
    result.event = fresh_      ? FrameEvent::First
                   : cut       ? FrameEvent::Cut
                   : regained  ? FrameEvent::Reinitialised
                   : restart_  ? FrameEvent::Repainted
                   : lost_     ? FrameEvent::Lost
                               : FrameEvent::Tracked;
    if (!restart_ && !lost_) {
        t0 = FrameClock::now();
        for (const LiveStroke& s : strokes_.live()) result.anchorsBefore.push_back(s.anchor);
        result.warpedPoints = strokes_.trackedPoints();
        strokes_.moveInto(warpAnchors(result.warpedPoints, matches_));
        for (const LiveStroke& s : strokes_.live()) result.anchorsAfter.push_back(s.anchor);
        result.stagesMs[Stage::Warping] += msSince(t0);
    }
}

const QuadBatch& CurlyStages::finishCpu(const cv::Mat& rgb8, uint32_t slot, FrameResult& result) {
    takeCorners(slot, result);
    auto t0 = FrameClock::now();
    result.field = gpuField_ ? gpuField_->pyramid(slot) : hostField_->pyramid();
    result.detail = gpuField_ ? gpuField_->detailMaps(slot) : hostField_->detailMaps();
    if (referencesRecorded_.at(slot)) strokes_.useReferences(gpuReferences_->references(slot), rgb8);
    result.stagesMs[Stage::Readback] += msSince(t0);

    CurlyFrame frame{rgb8, result.field, result.detail, frameIndex_, colours_.empty() ? nullptr : &colours_};
    t0 = FrameClock::now();
    if (restart_)
        strokes_.restart(frame, &result.plan);
    else
        strokes_.advance(frame, &result.plan);
    result.stagesMs[Stage::Tracing] += msSince(t0);
    // While tracking is lost the last tracked frame stays the reference for spotting a new scene.
    if (params_.coherence.enabled && !lost_) lastTrackedHistogram_ = histogram_;
    result.featureMatches = std::move(matches_);
    fresh_ = false;
    ++frameIndex_;

    t0 = FrameClock::now();
    result.strokes = strokes_.drawable();
    batch_.wide = !colours_.empty();
    const auto centreLines = strokes_.centreLines();
    buildQuads(result.strokes, int(params_.curly.layers.size()), params_.curly, batch_, &centreLines);
    result.stagesMs[Stage::Tracing] += msSince(t0);
    return batch_;
}

}  // namespace impasto
