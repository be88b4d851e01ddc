#include "strokes/curly_planner.hpp"

#include <algorithm>
#include <cmath>

#include "strokes/curly_evolution.hpp"

namespace impasto {

void strokeCentreLine(const std::vector<glm::vec2>& controls, const CurlyParams& params,
                      std::vector<CurveSample>& out) {
    if (params.tessellation == Tessellation::Fixed)
        sampleFixed(controls, out);
    else
        sampleAdaptive(controls, params.adaptiveTolerancePx, params.adaptiveMaxLengthPx, out);
}

float paintedRadius(float widthPx, float coverageCellPx) {
    // Farthest pixel centre of a coverage cell from the cell's centre.
    float cellReach = std::max(0.f, 0.5f * (coverageCellPx - 1.f)) * std::sqrt(2.f);
    float half = 0.5f * widthPx;
    return std::max(0.f, std::min(kPaintedCoreFraction * half, kOpaqueCoreFraction * half - cellReach));
}

std::vector<Stroke> planCurlyStrokes(const cv::Mat& rgb8, const TensorPyramid& field,
                                     const std::vector<DetailMap>& detail,
                                     const CurlyParams& params, uint64_t seed, PlanStats* stats) {
    // A still is the first frame of a video: every stroke is new.
    CurlyStrokeSet strokes(params, CoherenceParams{}, seed);
    strokes.restart({rgb8, field, detail, 0}, stats);
    return strokes.drawable();
}

}  // namespace impasto
