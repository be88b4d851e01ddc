#include "strokes/curly_planner.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "strokes/curly_evolution.hpp"

namespace impasto {

void strokeCentreLine(const std::vector<glm::vec2>& controls, const CurlyParams& params,
                      std::vector<CurveSample>& out) {
    if (params.tessellation == Tessellation::Fixed)
        sampleFixed(controls, out);
    else
        sampleAdaptive(controls, params.adaptiveTolerancePx, params.adaptiveMaxLengthPx, out);
}

float paintedRadius(float widthPx, float coverageCellPx, float narrowing) {
    // Farthest pixel centre of a coverage cell from the cell's centre.
    float cellReach = std::max(0.f, 0.5f * (coverageCellPx - 1.f)) * std::sqrt(2.f);
    float half = 0.5f * widthPx;
    return std::max(0.f, std::min(kPaintedCoreFraction * half, kOpaqueCoreFraction * half * narrowing - cellReach));
}

void markPainted(CoverageGrid& grid, const std::vector<CurveSample>& line, float widthPx) {
    if (line.size() == 1) grid.markDisc(line.front().position, paintedRadius(widthPx, grid.cellPx()));
    for (size_t i = 1; i < line.size(); ++i) {
        const CurveSample &a = line[i - 1], &b = line[i];
        const glm::vec2 chord = b.position - a.position;
        const float length = glm::length(chord);
        const float narrowing =
            length > 1e-6f ? std::min(std::abs(glm::dot(a.tangent, chord)), std::abs(glm::dot(b.tangent, chord))) / length
                           : 1.f;
        grid.markSegment(a.position, b.position, paintedRadius(widthPx, grid.cellPx(), std::min(narrowing, 1.f)));
    }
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
