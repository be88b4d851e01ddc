#include "frame/impressionist_stages.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <unordered_set>

#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "frame/compute_side.hpp"
#include "frame/gpu_frame.hpp"
#include "frame/scene_cut.hpp"
#include "paint/brushes.hpp"
#include "paint/stroke_quads.hpp"
#include "strokes/impressionist_clipping.hpp"
#include "strokes/impressionist_colour.hpp"
#include "strokes/impressionist_orientation.hpp"
#include "strokes/parallel_tasks.hpp"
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
      strokes_(params.impressionist, params.seed),
      tracker_(params.tracker) {
    if (!onGpu(ctx, params.impressionist.hiddenStrokesOn)) hidden_.emplace(width_, height_);
    if (ctx.properties().deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU) {
        hostClip_.emplace(width_, height_, clippingField(params.impressionist), FieldOutputs::Magnitude);
        hostOrient_.emplace(width_, height_, orientationField(params.impressionist), FieldOutputs::Pyramid);
    } else {
        clipField_.emplace(ctx, input.buffer(), width_, height_, clippingField(params.impressionist),
                           std::vector<uint32_t>{}, FieldOutputs::Magnitude, slots);
        orientField_.emplace(ctx, input.buffer(), width_, height_, orientationField(params.impressionist),
                             std::vector<uint32_t>{}, FieldOutputs::Pyramid, slots);
    }
    // With the artist's brushes the strokes are textured with them (Litwinowicz 1997 Color Plates 7-8).
    const CurlyParams& curly = params.curly;
    if (params.impressionist.brush == ImpressionistBrush::Textured || !curly.userBrushes.empty()) {
        CurlyParams atlas = curly;
        atlas.brushCount = std::max(1, curly.brushCount);
        brushes_ = brushChoice(params.impressionist.brushes, atlas, "impressionist.brushes");
        // A colour brush's RGBA layer follows every brush's relief layers (brushColourLayer).
        const uint32_t count = uint32_t(atlas.brushCount) + uint32_t(curly.userBrushes.size());
        for (uint32_t b : brushes_) {
            const bool colour = b >= uint32_t(atlas.brushCount) && !curly.userBrushes[b - atlas.brushCount].rgba.empty();
            colourLayers_.push_back(colour ? float(brushColourLayer(count, b) + 1) : 0.f);
        }
    }
    params_.curly.userBrushes.clear();  // the pixels stay with the renderer's atlas
}

void ImpressionistStages::reset() {
    fresh_ = true;
    tracker_.reset();
    previousGrey_.release();
    lastHistogram_.release();
    noiseSigma_ = previousNoise_ = -1.0;
    previewed_ = false;
    if (orientField_) orientField_->forgetVerdicts();
    if (hostOrient_) hostOrient_->forgetVerdicts();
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
    if (params_.impressionist.clip && clipField_) clipField_->record(cmd, timer, slot);
    if (gpuOrientation() && orientField_) {
        orientField_->setEdgeThreshold(nearZeroThreshold(params_.impressionist, noiseSigma_) / 255.f);
        orientField_->record(cmd, timer, slot);
    }
}

void ImpressionistStages::beginCpu(const cv::Mat& rgb8, FrameResult& result) {
    result.index = frameIndex_;
    // tensor_field: the blur + Sobel (+ pull-push) passes for clipping and orientation, on the GPU or
    // (a CPU driver) the host; orientation, clipping and colour: the CPU sampling per stroke.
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
    // The dense flow and the tracked features do not need each other: side by side, the flow first.
    // The host's fields (a CPU driver's) and the texture the flow starts from need one frame alone:
    // beside them too, the texture last, for the thread the flow leaves free.
    const double textureToNoise = params_.impressionist.flowTextureToNoise;
    const auto measure = [&](size_t task) {
        if (task == 0 && carry_) flow_ = denseFlow(previousGrey_, grey_, params_.impressionist.flow);
        if (task == 1 && coherent) matches = tracker_.track(grey_);
        if (task == 2) makeHostFields(rgb8, result);
        if (task == 3 && carry_ && textureToNoise > 0.0) measureFlowTexture(previousGrey_, flowTexture_);
    };
    forEachTask(4, 4, measure);
    if (carry_) {
        sharedMotion_ = dominantMotion(matches, grey_.size(), params_.coherence.minMatches).affine;
        keepMeasurableFlow(flow_, flowTexture_, previousNoise_, sharedMotion_, textureToNoise);
    }
    result.stagesMs[Stage::Flow] += msSince(t0);
}

void ImpressionistStages::makeHostFields(const cv::Mat& rgb8, FrameResult& result) {
    if (!hostClip_) return;
    const auto t0 = FrameClock::now();
    const ImpressionistParams& ip = params_.impressionist;
    const cv::Mat luminance = ip.clip || gpuOrientation() ? fieldLuminance(rgb8) : cv::Mat();
    if (ip.clip) hostClip_->compute(luminance);
    if (gpuOrientation()) {
        hostOrient_->setEdgeThreshold(nearZeroThreshold(ip, noiseSigma_) / 255.f);
        hostOrient_->compute(luminance);
        hostPyramid_ = hostOrient_->pyramid();
    }
    result.stagesMs.at(Stage::TensorField) += msSince(t0);
}

const QuadBatch& ImpressionistStages::finishCpu(const cv::Mat& rgb8, uint32_t slot, FrameResult& result) {
    const ImpressionistParams& ip = params_.impressionist;
    // What the strokes are shaded from: the fields (the host's, made beside the flow, or read back from
    // the GPU's passes), the colours, and without the pull-push the thin-plate directions. On a frame
    // carried over it runs beside the triangulation, so each part adds to its own stage's time through
    // at(), which reads the map without writing it.
    const auto makeShading = [&] {
        ImpressionistShading shading;
        auto t0 = FrameClock::now();
        if (hostClip_) {
            if (ip.clip) shading.magnitude = hostClip_->magnitude();
            if (gpuOrientation()) shading.field = std::move(hostPyramid_);
        } else {
            if (ip.clip) shading.magnitude = clipField_->magnitude(slot);
            if (gpuOrientation()) shading.field = orientField_->pyramid(slot);
            result.stagesMs.at(Stage::Readback) += msSince(t0);
        }
        if (colours_.empty()) {
            shading.colourSource = rgb8;  // sampled as floats where the strokes are (colourStrokes)
        } else {
            shading.colourSource = colours_;
            shading.colourCeiling = std::numeric_limits<float>::max();
        }
        t0 = FrameClock::now();
        if (!ip.constantAngle && !gpuOrientation())
            shading.directions = impasto::orientationField(impressionistIntensity(rgb8), ip, GradientFill::ThinPlate,
                                                           {}, noiseSigma_);
        result.stagesMs.at(Stage::Orientation) += msSince(t0);
        return shading;
    };

    // 2. Strokes (§3.C): moved by the flow, added and deleted on the triangulation, and shaded; or a
    // fresh grid. The triangulation needs no fields and is mostly one thread's work, so the shading of
    // the strokes that stay runs beside it.
    ImpressionistUpdateStats stats;
    const int thisFrame = frameIndex_;
    const int fadeFrames = ip.fadeFrames;
    if (carry_) {
        result.event = FrameEvent::Tracked;
        const uint32_t firstNew = strokes_.nextId();
        stats = strokes_.advance(flow_, sharedMotion_, makeShading, fadeFrames > 0 ? &removed_ : nullptr);
        result.stagesMs[Stage::Triangulation] += stats.triangulateMs;
        if (fadeFrames > 0) {
            births_.push_back({firstNew, thisFrame});
            // Strokes born longer ago than the fade are whole.
            while (!births_.empty() && thisFrame - births_.front().frame >= fadeFrames) births_.erase(births_.begin());
            updateGhosts();
        }
    } else {
        result.event = fresh_ ? FrameEvent::First : cut_ ? FrameEvent::Cut : FrameEvent::Repainted;
        const auto t0 = FrameClock::now();
        strokes_.place(rgb8.cols, rgb8.rows);
        result.stagesMs[Stage::Triangulation] += msSince(t0);
        // A new painting is whole at once, as the curly style's first frame.
        births_.clear();
        ghosts_.clear();
        strokes_.shade(makeShading(), &stats);
    }
    result.stagesMs[Stage::Orientation] += stats.orientationMs;
    result.stagesMs[Stage::Clipping] += stats.clippingMs;
    result.stagesMs[Stage::Colour] += stats.colourMs;
    if (params_.coherence.enabled) lastHistogram_ = histogram_;
    previousGrey_ = grey_;
    fresh_ = false;
    ++frameIndex_;

    // 3. One quad per stroke, in the display order (§3.A: a random order, new strokes spread in it).
    const auto t0 = FrameClock::now();
    QuadBatch& batch = batch_;
    batch.kind = QuadKind::StraightStroke;
    batch.wide = !colours_.empty();
    batch.quads.clear();
    batch.wideColours.clear();
    const auto& strokes = strokes_.strokes();
    const size_t n = strokes.size();
    // With room to grow, so that a count creeping up by a few strokes a frame does not reallocate (and
    // fault in) the whole buffer every frame.
    if (batch.quads.capacity() < n) batch.quads.reserve(n + n / 8);
    if (!published_ || published_.use_count() > 1)
        published_ = std::make_shared<std::vector<ImpressionistStroke>>();
    if (published_->capacity() < n) published_->reserve(n + n / 8);
    published_->resize(n);
    const float boil = params_.coherence.boilPx;
    const auto draw = [&](const ImpressionistStroke& s, glm::vec2 a, glm::vec2 b, float opacity,
                          std::vector<QuadInstance>& quads, std::vector<glm::vec4>& wide) {
        if (boil > 0.f) {
            // Drawn, never stored, so the strokes do not random-walk away.
            const glm::vec2 jitter = boilJitter(params_.seed, s.id, result.index, boil);
            a += jitter;
            b += jitter;
        }
        const size_t pick = brushes_.empty() ? 0 : s.id % brushes_.size();
        const uint32_t brush = brushes_.empty() ? kAntialiasedBrush : brushes_[pick];
        // The normals carry the stored colour perturbation, for colours sampled live on the GPU; the cap,
        // unused by straight strokes, a colour brush's RGBA layer + 1.
        quads.push_back({{a, b}, glm::vec4(s.dColour, s.dIntensity), {0.f, 0.f, 0.f, s.radius},
                         packColour(s.colour, opacity), brush, brushes_.empty() ? 0.f : colourLayers_[pick],
                         packColourPoint(s.centre)});
        if (batch.wide) wide.push_back(glm::vec4(s.colour, 1.f));
    };
    // The fading-out strokes go where they were in the order: after the live stroke before them. Most
    // strokes have none after them: a bit per id (modulo the filter's size, eight bits a ghost) says so
    // without hashing the id.
    std::unordered_multimap<uint32_t, const Ghost*> ghostsAfter;
    const uint32_t filterBits = std::bit_ceil(std::max<uint32_t>(64, uint32_t(8 * ghosts_.size())));
    std::vector<uint64_t> maybeAfter(filterBits / 64);
    for (const Ghost& g : ghosts_) {
        ghostsAfter.emplace(g.after, &g);
        const uint32_t bit = g.after & (filterBits - 1);
        maybeAfter[bit >> 6] |= 1ull << (bit & 63);
    }
    const auto drawGhostsAfter = [&](uint32_t id, std::vector<QuadInstance>& quads, std::vector<glm::vec4>& wide) {
        const uint32_t bit = id & (filterBits - 1);
        if (!(maybeAfter[bit >> 6] >> (bit & 63) & 1)) return;
        const auto [from, to] = ghostsAfter.equal_range(id);
        for (auto it = from; it != to; ++it)
            draw(it->second->stroke, it->second->a, it->second->b, float(it->second->left) / float(fadeFrames + 1),
                 quads, wide);
    };
    drawGhostsAfter(kFront, batch.quads, batch.wideColours);
    // In chunks over the pool's threads, each into its own storage, joined in order; the strokes the
    // frame reports are copied on the way (with their fades).
    constexpr size_t kChunk = 8192;
    const size_t chunks = (n + kChunk - 1) / kChunk;
    chunkQuads_.resize(std::max(chunkQuads_.size(), chunks));
    chunkWide_.resize(std::max(chunkWide_.size(), chunks));
    forEachTask(chunks, workerCount(n, kChunk), [&](size_t c) {
        // Filled apart and stored once (forEachTask).
        std::vector<QuadInstance> quads = std::move(chunkQuads_[c]);
        std::vector<glm::vec4> wide = std::move(chunkWide_[c]);
        quads.clear();
        wide.clear();
        for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
            const ImpressionistStroke& s = strokes[i];
            glm::vec2 a, b;
            drawnEnds(s, ip, a, b);
            const float opacity = fadeIn(s.id);
            draw(s, a, b, opacity, quads, wide);
            drawGhostsAfter(s.id, quads, wide);
            ImpressionistStroke& p = (*published_)[i] = s;
            if (!births_.empty()) p.opacity = opacity;
        }
        chunkQuads_[c] = std::move(quads);
        chunkWide_[c] = std::move(wide);
    });
    for (size_t c = 0; c < chunks; ++c) {
        batch.quads.insert(batch.quads.end(), chunkQuads_[c].begin(), chunkQuads_[c].end());
        batch.wideColours.insert(batch.wideColours.end(), chunkWide_[c].begin(), chunkWide_[c].end());
    }
    batch.layerStart = {0, uint32_t(batch.quads.size())};
    batch.strokesPerLayer = {uint32_t(n)};
    result.plan.strokesPerLayer = {int(n)};
    result.plan.bornStrokes = int(stats.added);
    result.plan.retiredDensity = int(stats.deleted);
    result.plan.retiredOutOfFrame = int(stats.movedOut);
    result.impressionist = published_;
    // What the GPU is given to draw: every stroke, or only those that leave paint.
    const QuadBatch* drawn = &batch_;
    if (hidden_) {
        hidden_->drop(batch_, visible_);
        drawn = &visible_;
    }
    result.stagesMs[Stage::Quads] += msSince(t0);
    return *drawn;
}

float ImpressionistStages::fadeIn(uint32_t id) const {
    // Ids grow with every birth: the newest birth at or below the id is the stroke's.
    for (auto it = births_.rbegin(); it != births_.rend(); ++it)
        if (id >= it->firstId) {
            const int age = frameIndex_ - 1 - it->frame;  // frameIndex_ already counts this frame
            const int fade = params_.impressionist.fadeFrames;
            return age < fade ? float(age + 1) / float(fade + 1) : 1.f;
        }
    return 1.f;
}

void ImpressionistStages::updateGhosts() {
    const auto carried = [&](glm::vec2 p) {
        const cv::Matx23f& m = sharedMotion_;
        return glm::vec2(m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2), m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2));
    };
    std::unordered_set<uint32_t> gone;
    for (const RemovedStroke& r : removed_) gone.insert(r.stroke.id);
    // The older ghosts fade on, with the motion the frame shares; one whose live stroke before it went
    // goes to the front.
    std::vector<Ghost> next;
    for (Ghost& g : ghosts_) {
        if (--g.left <= 0) continue;
        g.a = carried(g.a);
        g.b = carried(g.b);
        if (g.after != kFront && gone.count(g.after)) g.after = kFront;
        next.push_back(std::move(g));
    }
    // Strokes deleted (or pushed out) this frame fade out from where they were last painted.
    for (RemovedStroke& r : removed_) {
        Ghost g{std::move(r.stroke), {}, {}, r.after.value_or(kFront), params_.impressionist.fadeFrames};
        drawnEnds(g.stroke, params_.impressionist, g.a, g.b);
        g.a = carried(g.a);
        g.b = carried(g.b);
        next.push_back(std::move(g));
    }
    ghosts_ = std::move(next);
}

}  // namespace impasto
