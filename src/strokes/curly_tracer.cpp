#include "strokes/curly_tracer.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "strokes/reference_image.hpp"

namespace impasto {

const char* toString(TraceResult::StopReason reason) {
    switch (reason) {
        case TraceResult::MaxSteps: return "max_steps";
        case TraceResult::Colour: return "colour";
        case TraceResult::CutoffAngle: return "cutoff_angle";
        case TraceResult::LeftImage: return "left_image";
        case TraceResult::Region: return "region";
    }
    return "unknown";
}

TraceResult traceCurlyStroke(glm::vec2 anchor, const TensorPyramid& pyramid,
                             const LayerParams& layer, const ReferenceImage& reference,
                             const TraceRegion& region, const TraceHint& hint) {
    const float width = float(reference.width), height = float(reference.height);
    auto inside = [&](glm::vec2 p) { return p.x >= 0.f && p.y >= 0.f && p.x < width && p.y < height; };

    TraceResult r;
    r.controlPoints.reserve(size_t(std::max(layer.maxSteps, 0)) + 1);
    r.controlPoints.push_back(anchor);
    // Chen 2011 §3.3: the stroke keeps the colour of its starting region.
    r.colour = sampleReference(reference, anchor) / 255.f;
    const glm::vec3 strokeColour = hint.colour ? *hint.colour : r.colour * 255.f;
    if (!inside(anchor)) {
        r.reason = TraceResult::LeftImage;
        return r;
    }

    // Comparing cosines avoids an acos per step.
    const float h = hint.carriedSteps >= 0 ? hint.hysteresis : 0.f;
    const float cosEased = std::cos(glm::radians(std::min(89.f, layer.cutoffDeg * (1.f + h))));
    const float cosTight = std::cos(glm::radians(layer.cutoffDeg * (1.f - h)));
    const float cosPlain = std::cos(glm::radians(layer.cutoffDeg));
    const float colourEased = layer.colourThreshold * (1.f + h), colourTight = layer.colourThreshold * (1.f - h);
    const TensorLevel& field = pyramid.level(layer.fieldLevel);
    glm::vec2 p = anchor, previous = hint.heading;
    r.reason = TraceResult::MaxSteps;
    for (int steps = 0; steps < layer.maxSteps; ++steps) {
        const bool mayStop = steps >= layer.minSteps;
        const bool withinCarried = steps < hint.carriedSteps;
        const float cosCutoff = h > 0.f ? (withinCarried ? cosEased : cosTight) : cosPlain;
        const float colourThreshold = h > 0.f ? (withinCarried ? colourEased : colourTight) : layer.colourThreshold;
        glm::vec2 d = strokeDirectionOf(field.tensorAt(p));
        if (steps > 0 || previous != glm::vec2(0.f)) {
            // The tensor's direction is ambiguous by a half-turn; take the one without a kink.
            float c = glm::dot(d, previous);
            if (c < 0.f) d = -d, c = -c;
            if (steps > 0 && mayStop && c < cosCutoff) {
                r.reason = TraceResult::CutoffAngle;
                break;
            }
        }
        glm::vec2 q = p + layer.stepPx * d;
        if (!inside(q)) {
            r.reason = TraceResult::LeftImage;
            break;
        }
        if (!region.allows(q)) {
            r.reason = TraceResult::Region;
            break;
        }
        if (mayStop && colourDistance(sampleReference(reference, q), strokeColour,
                                      layer.colourSpace) > colourThreshold) {
            r.reason = TraceResult::Colour;
            break;
        }
        r.controlPoints.push_back(q);
        previous = d;
        p = q;
    }
    return r;
}

}  // namespace impasto
