#include "frame/impressionist_stages.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "frame/gpu_frame.hpp"
#include "frame/scene_cut.hpp"
#include "paint/stroke_quads.hpp"
#include "strokes/impressionist_clipping.hpp"
#include "strokes/impressionist_colour.hpp"
#include "strokes/impressionist_orientation.hpp"
#include "strokes/rng.hpp"
#include "track/dense_flow.hpp"
#include "track/dominant_motion.hpp"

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
    f.edgeHysteresis = p.nearZeroHysteresis;
    f.regionPx = 2;
    return f;
}

}  // namespace

ImpressionistStages::ImpressionistStages(const gpu::Context& ctx, const FrameInput& input, const PaintParams& params,
                                         uint32_t slots)
    : width_(input.width()),
      height_(input.height()),
      params_(params),
      clipField_(ctx, input.buffer(), width_, height_, clippingField(params.impressionist), {},
                 FieldOutputs::Magnitude, slots),
      orientField_(ctx, input.buffer(), width_, height_, orientationField(params.impressionist), {},
                   FieldOutputs::Pyramid, slots),
      strokes_(params.impressionist, params.seed),
      tracker_(params.tracker) {}

void ImpressionistStages::reset() {
    fresh_ = true;
    tracker_.reset();
    previousGrey_.release();
    lastHistogram_.release();
    noiseSigma_ = previousNoise_ = -1.0;
    previewed_ = false;
    orientField_.forgetVerdicts();
}

void ImpressionistStages::measureNoise(const cv::Mat& rgb8) {
    grey_ = flowGrey(rgb8);
    // Only for what reads it: the orientation's near-zero test, and what the flow can measure.
    const ImpressionistParams& ip = params_.impressionist;
    const bool read = (!ip.constantAngle && ip.directionToNoise > 0.f) ||
                      (params_.coherence.enabled && ip.flowTextureToNoise > 0.f);
    previousNoise_ = noiseSigma_;
    noiseSigma_ = read ? noiseSigma(grey_, noiseResponse_) : -1.0;
}

void ImpressionistStages::preview(const cv::Mat& rgb8) {
    measureNoise(rgb8);
    previewed_ = true;
}

// Each GPU field runs only when something reads it: the edges when strokes are clipped, the orientation
// field for the pull-push fill (the thin-plate fill and a constant angle need neither passes nor readback).
bool ImpressionistStages::gpuOrientation() const {
    const ImpressionistParams& ip = params_.impressionist;
    return !ip.constantAngle && ip.gradientFill == GradientFill::PullPush;
}

void ImpressionistStages::recordAnalysis(VkCommandBuffer cmd, gpu::GpuTimer& timer, uint32_t slot) {
    if (params_.impressionist.clip) clipField_.record(cmd, timer, slot);
    if (gpuOrientation()) {
        orientField_.setEdgeThreshold(nearZeroThreshold(params_.impressionist, noiseSigma_) / 255.f);
        orientField_.record(cmd, timer, slot);
    }
}

cv::Mat ImpressionistStages::directionsFromPyramid(const TensorPyramid& pyramid) const {
    cv::Mat directions(int(height_), int(width_), CV_32FC2);
    // Rows are independent: split them over the cores (the same values however they are split).
    cv::parallel_for_(cv::Range(0, int(height_)), [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) {
            auto* row = directions.ptr<cv::Vec2f>(y);
            for (int x = 0; x < int(width_); ++x) {
                glm::vec2 d = pyramid.strokeDirection(0, {float(x) + 0.5f, float(y) + 0.5f});
                row[x] = {d.x, d.y};
            }
        }
    });
    return directions;
}

void ImpressionistStages::beginCpu(const cv::Mat& rgb8, FrameResult& result) {
    result.index = frameIndex_;
    // tensor_field: the GPU blur + Sobel (+ pull-push) passes for clipping and orientation; orientation,
    // clipping and colour: the CPU sampling per stroke (orientation includes the direction image).
    result.stagesMs = {{Stage::TensorField, 0}, {Stage::Flow, 0},     {Stage::Triangulation, 0},
                       {Stage::Orientation, 0}, {Stage::Clipping, 0}, {Stage::Colour, 0},
                       {Stage::Quads, 0},       {Stage::Painting, 0}, {Stage::Readback, 0}};
    auto t0 = FrameClock::now();
    const bool coherent = params_.coherence.enabled;
    if (!previewed_) measureNoise(rgb8);
    previewed_ = false;
    flow_.release();
    histogram_.release();
    if (coherent) histogram_ = SceneCutDetector::histogram(rgb8);
    cut_ = !fresh_ && coherent && SceneCutDetector::distance(histogram_, lastHistogram_) > params_.coherence.cutThreshold;
    carry_ = !fresh_ && coherent && !cut_ && !previousGrey_.empty();
    // The features that measure the motion the frame shares are tracked on every coherent frame, so
    // the tracker always holds the frame before; a cut starts it afresh.
    if (cut_) tracker_.reset();
    FeatureMatches matches;
    if (coherent) matches = tracker_.track(grey_);
    if (carry_) {
        flow_ = denseFlow(previousGrey_, grey_, params_.impressionist.flow);
        sharedMotion_ = dominantMotion(matches, grey_.size(), params_.coherence.minMatches).affine;
        keepMeasurableFlow(flow_, previousGrey_, previousNoise_, sharedMotion_,
                           params_.impressionist.flowTextureToNoise, flowTexture_);
    }
    result.stagesMs[Stage::Flow] += msSince(t0);
}

const QuadBatch& ImpressionistStages::finishCpu(const cv::Mat& rgb8, uint32_t slot, FrameResult& result) {
    const ImpressionistParams& ip = params_.impressionist;
    auto t0 = FrameClock::now();
    ImpressionistShading shading;
    if (ip.clip) shading.magnitude = clipField_.magnitude(slot);
    TensorPyramid orientation;
    if (gpuOrientation()) orientation = orientField_.pyramid(slot);
    result.stagesMs[Stage::Readback] += msSince(t0);
    t0 = FrameClock::now();
    if (colours_.empty()) {
        shading.colourSource = impressionistColourSource(rgb8);
    } else {
        shading.colourSource = colours_;
        shading.colourCeiling = std::numeric_limits<float>::max();
    }
    result.stagesMs[Stage::Colour] += msSince(t0);

    // 2. Strokes (§3.C): moved by the flow, added and deleted on the triangulation; or a fresh grid.
    t0 = FrameClock::now();
    ImpressionistUpdateStats stats;
    if (carry_) {
        result.event = FrameEvent::Tracked;
        stats = strokes_.moveAddDelete(flow_, sharedMotion_);
    } else {
        result.event = fresh_ ? FrameEvent::First : cut_ ? FrameEvent::Cut : FrameEvent::Repainted;
        strokes_.place(rgb8.cols, rgb8.rows);
    }
    result.stagesMs[Stage::Triangulation] += msSince(t0);

    t0 = FrameClock::now();
    if (!ip.constantAngle) {
        if (gpuOrientation()) {
            shading.directions = directionsFromPyramid(orientation);
        } else {
            shading.directions = impasto::orientationField(impressionistIntensity(rgb8), ip, GradientFill::ThinPlate,
                                                           {}, noiseSigma_);
        }
    }
    result.stagesMs[Stage::Orientation] += msSince(t0);
    strokes_.shade(shading, &stats);
    result.stagesMs[Stage::Orientation] += stats.orientationMs;
    result.stagesMs[Stage::Clipping] += stats.clippingMs;
    result.stagesMs[Stage::Colour] += stats.colourMs;
    if (params_.coherence.enabled) lastHistogram_ = histogram_;
    previousGrey_ = grey_;
    fresh_ = false;
    ++frameIndex_;

    // 3. One quad per stroke, in the display order (§3.A: a random order, new strokes spread in it).
    t0 = FrameClock::now();
    QuadBatch& batch = batch_;
    batch.kind = QuadKind::StraightStroke;
    batch.wide = !colours_.empty();
    batch.quads.clear();
    batch.wideColours.clear();
    const auto& strokes = strokes_.strokes();
    // With room to grow, so that a count creeping up by a few strokes a frame does not reallocate (and
    // fault in) the whole buffer every frame.
    if (batch.quads.capacity() < strokes.size()) batch.quads.reserve(strokes.size() + strokes.size() / 8);
    const uint32_t brushes = uint32_t(std::max(1, params_.curly.brushCount));
    const float boil = params_.coherence.boilPx;
    for (const ImpressionistStroke& s : strokes) {
        glm::vec2 a, b;
        drawnEnds(s, ip, a, b);
        if (boil > 0.f) {
            // Drawn, never stored, so the strokes do not random-walk away.
            const glm::vec2 jitter = boilJitter(params_.seed, s.id, result.index, boil);
            a += jitter;
            b += jitter;
        }
        uint32_t brush = ip.brush == ImpressionistBrush::Textured ? s.id % brushes : kAntialiasedBrush;
        // The normals carry the stored colour perturbation, for colours sampled live on the GPU.
        batch.quads.push_back({{a, b}, glm::vec4(s.dColour, s.dIntensity), {0.f, 0.f, 0.f, s.radius},
                               packColour(s.colour, 1.f), brush, 0.f, packColourPoint(s.centre)});
        if (batch.wide) batch.wideColours.push_back(glm::vec4(s.colour, 1.f));
    }
    batch.layerStart = {0, uint32_t(batch.quads.size())};
    batch.strokesPerLayer = {uint32_t(strokes.size())};
    result.plan.strokesPerLayer = {int(strokes.size())};
    result.plan.bornStrokes = int(stats.added);
    result.plan.retiredDensity = int(stats.deleted);
    result.plan.retiredOutOfFrame = int(stats.movedOut);
    if (!published_ || published_.use_count() > 1)
        published_ = std::make_shared<std::vector<ImpressionistStroke>>();
    // Into the capacity of an earlier frame's, with room to grow likewise.
    if (published_->capacity() < strokes.size()) published_->reserve(strokes.size() + strokes.size() / 8);
    published_->assign(strokes.begin(), strokes.end());
    result.impressionist = published_;
    result.stagesMs[Stage::Quads] += msSince(t0);

    return batch_;
}

}  // namespace impasto
