#include "base/params.hpp"

namespace impasto {

std::vector<LayerParams> defaultCurlyLayers() {
    // Coarse layers take a smaller cut-off angle and a larger colour threshold (Chen 2011 §3.3).
    return {
        {.name = "coarse", .cellPx = 14.f, .widthPx = 22.f, .stepPx = 8.f, .minSteps = 2, .maxSteps = 14,
         .colourThreshold = 38.f, .cutoffDeg = 28.f, .fieldLevel = 2, .blurSigma = 5.f,
         .minDetail = DetailClass::Textureless},
        {.name = "middle", .cellPx = 12.f, .widthPx = 11.f, .stepPx = 4.f, .minSteps = 2, .maxSteps = 14,
         .colourThreshold = 26.f, .cutoffDeg = 40.f, .fieldLevel = 1, .blurSigma = 2.5f,
         .minDetail = DetailClass::Middle},
        {.name = "fine", .cellPx = 6.f, .widthPx = 6.f, .stepPx = 3.f, .minSteps = 2, .maxSteps = 12,
         .colourThreshold = 18.f, .cutoffDeg = 55.f, .fieldLevel = 0, .blurSigma = 1.2f,
         .minDetail = DetailClass::High},
    };
}

PaintParams defaultParams() { return {}; }

}  // namespace impasto
