#include "strokes/curly_planner.hpp"

#include <algorithm>
#include <cmath>

#include "strokes/reference_image.hpp"
#include "strokes/rng.hpp"

namespace impasto {
namespace {

// Purposes of the random streams (StrokeRng::stream), one stream per purpose and layer.
enum : uint64_t { kJitterStream = 1, kOrderStream = 2, kBrushStream = 3 };

struct Anchor {
    glm::vec2 position;
    int cellX, cellY;
};

// Extent of grid cell i along an axis, cut at the image border.
void cellSpan(int i, float cellPx, int imagePx, float& lo, float& hi) {
    lo = float(i) * cellPx;
    hi = std::min(float(i + 1) * cellPx, float(imagePx));
}

// Chen 2011 §3.2.1: one anchor at the centre of every grid cell of the layer; jittered so the
// grid does not show, and kept inside its cell so cells and anchors stay one to one.
std::vector<Anchor> gridAnchors(int width, int height, const LayerParams& layer,
                                const DetailMap* detail, float jitter, uint64_t seed, int layerIndex) {
    const int cols = std::max(1, int(std::ceil(float(width) / layer.cellPx)));
    const int rows = std::max(1, int(std::ceil(float(height) / layer.cellPx)));
    StrokeRng rng = StrokeRng::stream(seed, kJitterStream, uint64_t(layerIndex));
    const float reach = jitter * layer.cellPx;
    std::vector<Anchor> anchors;
    anchors.reserve(size_t(cols) * size_t(rows));
    for (int y = 0; y < rows; ++y) {
        for (int x = 0; x < cols; ++x) {
            // Drawn for every cell, eligible or not, so one cell's jitter never depends on
            // another cell's detail class.
            float jx = (2.f * rng.uniform01() - 1.f) * reach;
            float jy = (2.f * rng.uniform01() - 1.f) * reach;
            float x0, x1, y0, y1;
            cellSpan(x, layer.cellPx, width, x0, x1);
            cellSpan(y, layer.cellPx, height, y0, y1);
            glm::vec2 centre{0.5f * (x0 + x1), 0.5f * (y0 + y1)};
            if (detail && detail->width > 0 && detail->atPixel(centre) < layer.minDetail) continue;
            // The upper bounds are exclusive: stay a hair inside.
            glm::vec2 p{std::clamp(centre.x + jx, x0, std::nextafter(x1, x0)),
                        std::clamp(centre.y + jy, y0, std::nextafter(y1, y0))};
            anchors.push_back({p, x, y});
        }
    }
    // Fisher-Yates with our own generator: a seeded random painting order.
    StrokeRng order = StrokeRng::stream(seed, kOrderStream, uint64_t(layerIndex));
    for (size_t i = anchors.size(); i > 1; --i) std::swap(anchors[i - 1], anchors[order.below(uint32_t(i))]);
    return anchors;
}

}  // namespace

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
    std::vector<Stroke> strokes;
    PlanStats local;
    PlanStats& st = stats ? *stats : local;
    st = PlanStats{};
    const size_t layerCount = params.layers.size();
    st.anchorsPerLayer.assign(layerCount, 0);
    st.skippedPaintedPerLayer.assign(layerCount, 0);
    st.strokesPerLayer.assign(layerCount, 0);
    st.controlPointsPerLayer.assign(layerCount, 0);
    if (rgb8.empty() || layerCount == 0) return strokes;

    const int width = rgb8.cols, height = rgb8.rows;
    std::vector<CurveSample> line;  // reused for every stroke
    for (size_t li = 0; li < layerCount; ++li) {
        const LayerParams& layer = params.layers[li];
        const int layerIndex = int(li);
        const DetailMap* map = li < detail.size() && detail[li].width > 0 ? &detail[li] : nullptr;
        const cv::Mat reference = makeReference(rgb8, layer.blurSigma);
        const TraceRegion region{map, layer.minDetail};
        const float radius = paintedRadius(layer.widthPx);
        CoverageGrid painted(width, height, kCoverageCellPx, layer.cellPx);
        StrokeRng brushes = StrokeRng::stream(seed, kBrushStream, uint64_t(layerIndex));

        auto plan = [&](glm::vec2 anchor) {
            TraceResult t = traceCurlyStroke(anchor, field, layer, reference, region);
            ++st.stopReasons[size_t(t.reason)];
            strokeCentreLine(t.controlPoints, params, line);
            // Chen 2011 §3.3: what this stroke covers is painted for the rest of the layer.
            painted.markPolyline(line, radius);
            Stroke s;
            s.id = uint32_t(strokes.size());
            s.layer = layerIndex;
            s.controlPoints = std::move(t.controlPoints);
            s.colour = t.colour;
            s.widthPx = layer.widthPx;
            s.brush = params.brushCount > 0 ? brushes.below(uint32_t(params.brushCount)) : 0u;
            s.opacity = 1.f;
            st.controlPointsPerLayer[li] += int(s.controlPoints.size());
            ++st.strokesPerLayer[li];
            strokes.push_back(std::move(s));
        };

        std::vector<Anchor> anchors =
            gridAnchors(width, height, layer, map, params.anchorJitter, seed, layerIndex);
        st.anchorsPerLayer[li] = int(anchors.size());
        for (const Anchor& a : anchors) {
            if (painted.markedAt(a.position) &&
                painted.layerCellPainted(a.cellX, a.cellY) >= kSkipPaintedShare) {
                ++st.skippedPaintedPerLayer[li];
                continue;
            }
            plan(a.position);
        }

        if (li == 0) {
            // No canvas may show through (DESIGN "Coverage"): a coarse stroke from every hole.
            // Marks are never removed, so one raster pass closes them all; each stroke marks at
            // least its own anchor's cell, so the pass ends.
            for (int y = 0; y < painted.height(); ++y) {
                for (int x = 0; x < painted.width(); ++x) {
                    if (painted.marked(x, y)) continue;
                    plan(painted.centre(x, y));
                    painted.mark(x, y);
                    ++st.gapFillStrokes;
                }
            }
            st.coarseCoverageComplete = painted.complete();
        }
    }
    return strokes;
}

}  // namespace impasto
