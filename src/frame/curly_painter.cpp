#include "frame/curly_painter.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "frame/gpu_frame.hpp"
#include "frame/scene_cut.hpp"
#include "paint/brushes.hpp"
#include "strokes/anchor_warp.hpp"

namespace impasto {
namespace {

std::vector<uint32_t> layerCells(const CurlyParams& p) {
    std::vector<uint32_t> cells;
    for (const LayerParams& l : p.layers) cells.push_back(uint32_t(std::max(1.f, std::round(l.cellPx))));
    return cells;
}

}  // namespace

const char* toString(FrameEvent e) {
    switch (e) {
        case FrameEvent::First: return "first";
        case FrameEvent::Tracked: return "tracked";
        case FrameEvent::Lost: return "lost";
        case FrameEvent::Cut: return "cut";
        case FrameEvent::Repainted: return "repainted";
    }
    return "?";
}

CurlyPainter::CurlyPainter(const gpu::Context& ctx, uint32_t width, uint32_t height, const PaintParams& params)
    : ctx_(ctx),
      width_(width),
      height_(height),
      params_(params),
      recorder_(ctx),
      timer_(ctx, 32),
      field_(ctx, width, height, params.curly.field, layerCells(params.curly)),
      renderer_(ctx, width, height, makeBrushAtlas(std::max(1, params.curly.brushCount)), params.curly.light),
      tracker_(params.tracker),
      strokes_(params.curly, params.coherence, params.seed) {}

void CurlyPainter::reset() {
    fresh_ = true;
    tracker_.reset();
    lastTrackedHistogram_ = cv::Mat();
}

FrameResult CurlyPainter::paint(const cv::Mat& rgb8) {
    auto start = FrameClock::now();
    FrameResult result;
    result.index = frameIndex_;
    result.stagesMs = {{"tensor_field", 0}, {"tracking", 0}, {"warping", 0},
                       {"tracing", 0},      {"painting", 0}, {"readback", 0}};

    // 1. Tensor field on the GPU; the CPU tracks features meanwhile.
    cv::Mat rgba;
    cv::cvtColor(rgb8, rgba, cv::COLOR_RGB2RGBA);
    field_.upload(rgba);
    VkCommandBuffer cmd = recorder_.begin();
    timer_.reset(cmd);
    field_.record(cmd, timer_);
    recorder_.submit("tensor field");

    auto t0 = FrameClock::now();
    const bool coherent = params_.coherence.enabled;
    FeatureMatches matches;
    cv::Mat histogram;
    if (coherent) {
        cv::Mat grey;
        cv::cvtColor(rgb8, grey, cv::COLOR_RGB2GRAY);
        matches = tracker_.track(grey);
        histogram = SceneCutDetector::histogram(rgb8);
    }
    result.matches = int(matches.current.size());
    result.stagesMs["tracking"] += msSince(t0);

    recorder_.wait("tensor field");
    collectGpuTimes(timer_, result);
    t0 = FrameClock::now();
    result.field = field_.pyramid();
    result.detail = field_.detailMaps();
    result.stagesMs["readback"] += msSince(t0);

    // 2. Strokes: from scratch, or carried over (Chen 2011 §3.2-3.4).
    CurlyFrame frame{rgb8, result.field, result.detail, frameIndex_};
    bool cut = !fresh_ && coherent &&
               SceneCutDetector::distance(histogram, lastTrackedHistogram_) > params_.coherence.cutThreshold;
    bool lost = !fresh_ && coherent && !cut && result.matches < params_.coherence.minMatches;
    if (fresh_ || !coherent || cut) {
        result.event = fresh_ ? FrameEvent::First : cut ? FrameEvent::Cut : FrameEvent::Repainted;
        t0 = FrameClock::now();
        strokes_.restart(frame, &result.plan);
        result.stagesMs["tracing"] += msSince(t0);
    } else {
        result.event = lost ? FrameEvent::Lost : FrameEvent::Tracked;
        t0 = FrameClock::now();
        if (!lost) {
            for (const LiveStroke& s : strokes_.live()) result.anchorsBefore.push_back(s.anchor);
            strokes_.moveInto(warpAnchors(strokes_.trackedPoints(), matches));
            for (const LiveStroke& s : strokes_.live()) result.anchorsAfter.push_back(s.anchor);
        }
        result.stagesMs["warping"] += msSince(t0);
        t0 = FrameClock::now();
        strokes_.advance(frame, &result.plan);
        result.stagesMs["tracing"] += msSince(t0);
    }
    // While tracking is lost the last tracked frame stays the reference for spotting a new scene.
    if (coherent && !lost) lastTrackedHistogram_ = histogram;
    result.featureMatches = std::move(matches);
    fresh_ = false;

    t0 = FrameClock::now();
    result.strokes = strokes_.drawable();
    QuadBatch batch = buildQuads(result.strokes, int(params_.curly.layers.size()), params_.curly);
    result.stagesMs["tracing"] += msSince(t0);
    for (size_t l = 0; l + 1 < batch.layerStart.size(); ++l)
        result.quadsPerLayer.push_back(batch.layerStart[l + 1] - batch.layerStart[l]);

    // 3. Paint on the GPU and read the canvas back.
    paintAndRead(recorder_, timer_, renderer_, batch, params_.canvas, result);
    result.totalMs = msSince(start);
    ++frameIndex_;
    return result;
}

double CurlyPainter::rawDrawMs() { return impasto::rawDrawMs(recorder_, timer_, renderer_, params_.canvas); }

}  // namespace impasto
