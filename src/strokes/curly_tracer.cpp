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
                             const LayerParams& layer, const cv::Mat& reference,
                             const TraceRegion& region, glm::vec2 heading) {
    const float width = float(reference.cols), height = float(reference.rows);
    auto inside = [&](glm::vec2 p) { return p.x >= 0.f && p.y >= 0.f && p.x < width && p.y < height; };

    TraceResult r;
    r.controlPoints.reserve(size_t(std::max(layer.maxSteps, 0)) + 1);
    r.controlPoints.push_back(anchor);
    // Chen 2011 §3.3: the stroke keeps the colour of its starting region.
    const glm::vec3 strokeColour = sampleReference(reference, anchor);
    r.colour = strokeColour / 255.f;
    if (!inside(anchor)) {
        r.reason = TraceResult::LeftImage;
        return r;
    }

    // Comparing cosines avoids an acos per step.
    const float cosCutoff = std::cos(glm::radians(layer.cutoffDeg));
    glm::vec2 p = anchor, previous = heading;
    r.reason = TraceResult::MaxSteps;
    for (int steps = 0; steps < layer.maxSteps; ++steps) {
        const bool mayStop = steps >= layer.minSteps;
        glm::vec2 d = pyramid.strokeDirection(layer.fieldLevel, p);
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
                                      layer.colourSpace) > layer.colourThreshold) {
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
