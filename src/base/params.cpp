#include "base/params.hpp"

namespace impasto {

std::vector<LayerParams> defaultCurlyLayers() {
    // Coarse layers take a smaller cut-off angle and a larger colour threshold (Chen 2011 §3.3).
    LayerParams coarse;
    coarse.name = "coarse";
    coarse.cellPx = 14.f;
    coarse.widthPx = 22.f;
    coarse.stepPx = 8.f;
    coarse.minSteps = 2;
    coarse.maxSteps = 14;
    coarse.colourThreshold = 38.f;
    coarse.cutoffDeg = 28.f;
    coarse.fieldLevel = 2;
    coarse.blurSigma = 5.f;
    coarse.minDetail = DetailClass::Textureless;

    LayerParams middle;
    middle.name = "middle";
    middle.cellPx = 12.f;
    middle.widthPx = 11.f;
    middle.stepPx = 4.f;
    middle.minSteps = 2;
    middle.maxSteps = 14;
    middle.colourThreshold = 26.f;
    middle.cutoffDeg = 40.f;
    middle.fieldLevel = 1;
    middle.blurSigma = 2.5f;
    middle.minDetail = DetailClass::Middle;

    LayerParams fine;
    fine.name = "fine";
    fine.cellPx = 6.f;
    fine.widthPx = 6.f;
    fine.stepPx = 3.f;
    fine.minSteps = 2;
    fine.maxSteps = 12;
    fine.colourThreshold = 18.f;
    fine.cutoffDeg = 55.f;
    fine.fieldLevel = 0;
    fine.blurSigma = 1.2f;
    fine.minDetail = DetailClass::High;
    return {coarse, middle, fine};
}

PaintParams defaultParams() {
    PaintParams p;
    p.curly.layers = defaultCurlyLayers();
    return p;
}

}  // namespace impasto
