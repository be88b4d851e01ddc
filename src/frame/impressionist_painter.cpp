#include "frame/impressionist_painter.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "frame/gpu_frame.hpp"
#include "frame/scene_cut.hpp"
#include "paint/brushes.hpp"
#include "paint/stroke_quads.hpp"
#include "strokes/impressionist_clipping.hpp"
#include "strokes/impressionist_colour.hpp"
#include "strokes/impressionist_orientation.hpp"
#include "track/dense_flow.hpp"

namespace impasto {
namespace {

// Litwinowicz 1997 §3.A: the edges that clip strokes, from a blurred intensity. Only the rise and
// fall of the Sobel magnitude matters, so the tensor passes' luminance in [0, 1] serves as it is.
FieldParams clippingField(const ImpressionistParams& p) {
    FieldParams f;
    f.blurSigma = p.clipBlurSigma;
    f.edgeThreshold = 0.f;
    return f;
}

// §3.B: the gradient of a wider blur; near-zero gradients (|Gx|, |Gy| < 3 on the paper's 0..255
// scale) hold no direction and are filled by the tensor pyramid's pull-push from the good ones.
FieldParams orientationField(const ImpressionistParams& p) {
    FieldParams f;
    f.blurSigma = orientationBlurSigma(p);
    f.edgeThreshold = p.nearZeroGradient / 255.f;
    f.regionPx = 2;
    return f;
}

}  // namespace

ImpressionistPainter::ImpressionistPainter(const gpu::Context& ctx, uint32_t width, uint32_t height,
                                           const PaintParams& params)
    : ctx_(ctx),
      width_(width),
      height_(height),
      params_(params),
      recorder_(ctx),
      timer_(ctx, 32),
      clipField_(ctx, width, height, clippingField(params.impressionist), {}, true),
      orientField_(ctx, width, height, orientationField(params.impressionist), {}),
      renderer_(ctx, width, height, makeBrushAtlas(std::max(1, params.curly.brushCount)), params.curly.light),
      strokes_(params.impressionist, params.seed) {}

void ImpressionistPainter::reset() {
    fresh_ = true;
    previousGrey_.release();
    lastHistogram_.release();
}

cv::Mat ImpressionistPainter::directionsFromPyramid(const TensorPyramid& pyramid) const {
    cv::Mat directions(int(height_), int(width_), CV_32FC2);
    for (int y = 0; y < int(height_); ++y) {
        auto* row = directions.ptr<cv::Vec2f>(y);
        for (int x = 0; x < int(width_); ++x) {
            glm::vec2 d = pyramid.strokeDirection(0, {float(x) + 0.5f, float(y) + 0.5f});
            row[x] = {d.x, d.y};
        }
    }
    return directions;
}

FrameResult ImpressionistPainter::paint(const cv::Mat& rgb8) {
    auto start = FrameClock::now();
    FrameResult result;
    result.index = frameIndex_;
    // tensor_field: the GPU blur + Sobel (+ pull-push) passes for clipping and orientation; orientation,
    // clipping and colour: the CPU sampling per stroke (orientation includes the direction image).
    result.stagesMs = {{"tensor_field", 0}, {"flow", 0},   {"triangulation", 0}, {"orientation", 0},
                       {"clipping", 0},     {"colour", 0}, {"quads", 0},         {"painting", 0},
                       {"readback", 0}};
    const ImpressionistParams& ip = params_.impressionist;

    // 1. Edges and orientation on the GPU, while the CPU computes the flow.
    cv::Mat rgba;
    cv::cvtColor(rgb8, rgba, cv::COLOR_RGB2RGBA);
    // Each GPU field runs only when something reads it: the edges when strokes are clipped, the orientation
    // field for the pull-push fill (the thin-plate fill and a constant angle need neither passes nor readback).
    if (ip.clip) clipField_.upload(rgba);
    const bool gpuOrientation = !ip.constantAngle && ip.gradientFill == GradientFill::PullPush;
    if (gpuOrientation) orientField_.upload(rgba);
    VkCommandBuffer cmd = recorder_.begin();
    timer_.reset(cmd);
    if (ip.clip) clipField_.record(cmd, timer_);
    if (gpuOrientation) orientField_.record(cmd, timer_);
    recorder_.submit("edges and orientation");

    auto t0 = FrameClock::now();
    const bool coherent = params_.coherence.enabled;
    cv::Mat grey = flowGrey(rgb8), flow, histogram;
    if (coherent) histogram = SceneCutDetector::histogram(rgb8);
    bool cut = !fresh_ && coherent &&
               SceneCutDetector::distance(histogram, lastHistogram_) > params_.coherence.cutThreshold;
    bool carry = !fresh_ && coherent && !cut && !previousGrey_.empty();
    if (carry) flow = denseFlow(previousGrey_, grey, ip.flow);
    result.stagesMs["flow"] += msSince(t0);

    recorder_.wait("edges and orientation");
    collectGpuTimes(timer_, result);
    t0 = FrameClock::now();
    ImpressionistShading shading;
    if (ip.clip) shading.magnitude = clipField_.magnitude();
    TensorPyramid orientation;
    if (gpuOrientation) orientation = orientField_.pyramid();
    result.stagesMs["readback"] += msSince(t0);
    t0 = FrameClock::now();
    shading.colourSource = impressionistColourSource(rgb8);
    result.stagesMs["colour"] += msSince(t0);

    // 2. Strokes (§3.C): moved by the flow, added and deleted on the triangulation; or a fresh grid.
    t0 = FrameClock::now();
    ImpressionistUpdateStats stats;
    if (carry) {
        result.event = FrameEvent::Tracked;
        stats = strokes_.moveAddDelete(flow);
    } else {
        result.event = fresh_ ? FrameEvent::First : cut ? FrameEvent::Cut : FrameEvent::Repainted;
        strokes_.place(rgb8.cols, rgb8.rows);
    }
    result.stagesMs["triangulation"] += msSince(t0);

    t0 = FrameClock::now();
    if (!ip.constantAngle) {
        if (gpuOrientation) {
            shading.directions = directionsFromPyramid(orientation);
        } else {
            shading.directions = impasto::orientationField(impressionistIntensity(rgb8), ip, GradientFill::ThinPlate);
        }
    }
    result.stagesMs["orientation"] += msSince(t0);
    strokes_.shade(shading, &stats);
    result.stagesMs["orientation"] += stats.orientationMs;
    result.stagesMs["clipping"] += stats.clippingMs;
    result.stagesMs["colour"] += stats.colourMs;
    if (coherent) lastHistogram_ = histogram;
    previousGrey_ = grey;
    fresh_ = false;

    // 3. One quad per stroke, in the display order (§3.A: a random order, new strokes spread in it).
    t0 = FrameClock::now();
    QuadBatch batch;
    batch.kind = QuadKind::StraightStroke;
    const auto& strokes = strokes_.strokes();
    batch.quads.reserve(strokes.size());
    const uint32_t brushes = uint32_t(std::max(1, params_.curly.brushCount));
    for (const ImpressionistStroke& s : strokes) {
        glm::vec2 a, b;
        drawnEnds(s, ip, a, b);
        uint32_t brush = ip.brush == ImpressionistBrush::Textured ? s.id % brushes : kAntialiasedBrush;
        batch.quads.push_back({{a, b}, glm::vec4(0.f), {0.f, 0.f, 0.f, s.radius}, packColour(s.colour, 1.f), brush,
                               0.f, 0.f});
    }
    batch.layerStart = {0, uint32_t(batch.quads.size())};
    batch.strokesPerLayer = {uint32_t(strokes.size())};
    result.quadsPerLayer = {uint32_t(batch.quads.size())};
    result.plan.strokesPerLayer = {int(strokes.size())};
    result.plan.bornStrokes = int(stats.added);
    result.plan.retiredDensity = int(stats.deleted);
    result.plan.retiredOutOfFrame = int(stats.movedOut);
    result.impressionist = strokes;
    result.stagesMs["quads"] += msSince(t0);

    paintAndRead(recorder_, timer_, renderer_, batch, params_.canvas, result);
    result.totalMs = msSince(start);
    ++frameIndex_;
    return result;
}

double ImpressionistPainter::rawDrawMs() { return impasto::rawDrawMs(recorder_, timer_, renderer_, params_.canvas); }

}  // namespace impasto
