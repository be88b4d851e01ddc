// Tracing one curly stroke through the tensor field, from its anchor until colour, curvature,
// the image border, a forbidden region or the step budget stops it.
// Chen 2011 §3.3, after Hertzmann 1998.
#pragma once

#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <opencv2/core/mat.hpp>

#include "base/params.hpp"
#include "field/tensor_pyramid.hpp"
#include "strokes/reference_image.hpp"

namespace impasto {

struct TraceResult {
    enum StopReason { MaxSteps, Colour, CutoffAngle, LeftImage, Region };
    static constexpr int kStopReasonCount = 5;

    std::vector<glm::vec2> controlPoints;  // C0 = the anchor, then one point per step
    glm::vec3 colour{0.f};                 // the reference colour at the anchor, in 0..1
    StopReason reason = MaxSteps;
};

const char* toString(TraceResult::StopReason reason);

// Where a layer's strokes may go. Chen 2011 §3: a coarse stroke may cross into fine regions,
// never the reverse, so a stroke of a layer stops before entering a region of that layer's
// detail map whose class is below `minDetail`. No map (or minDetail = Textureless): anywhere.
struct TraceRegion {
    const DetailMap* detail = nullptr;
    DetailClass minDetail = DetailClass::Textureless;

    bool allows(glm::vec2 px) const {
        return detail == nullptr || minDetail == DetailClass::Textureless ||
               detail->atPixel(px) >= minDetail;
    }
};

// What a stroke carried from the previous frame tells its fresh trace (Chen 2011 §3.4), so that
// sensor noise does not make it flip between lengths: a Schmitt trigger on the stop conditions.
struct TraceHint {
    glm::vec2 heading{0.f};          // the first step goes this way when non-zero
    int carriedSteps = -1;           // the carried stroke's length in steps; -1 for a new stroke
    float hysteresis = 0.f;          // colour threshold and cut-off angle x (1 + h) up to carriedSteps, x (1 - h) after
    const glm::vec3* colour = nullptr;  // compare with this colour (0..255) instead of the anchor's
};

// Traces from `anchor` (pixels; the anchor's own region is not checked). `reference` is the
// layer's image, already blurred with layer.blurSigma (makeReference), and gives the frame's
// bounds. Each step moves layer.stepPx along pyramid.strokeDirection at layer.fieldLevel, signed
// to turn by less than 90 degrees (the first step follows hint.heading when it is non-zero — a
// carried stroke keeps its way — else the sign the field returns, so tracing is deterministic).
// Colour and cut-off angle stops apply only once layer.minSteps steps exist; leaving the image or
// entering a forbidden region stops at once.
TraceResult traceCurlyStroke(glm::vec2 anchor, const TensorPyramid& pyramid,
                             const LayerParams& layer, const ReferenceImage& reference,
                             const TraceRegion& region = {}, const TraceHint& hint = {});

}  // namespace impasto
