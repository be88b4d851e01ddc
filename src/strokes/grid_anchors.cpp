#include "strokes/grid_anchors.hpp"

#include <algorithm>
#include <cmath>

#include "strokes/rng.hpp"

namespace impasto {
namespace {

// Purposes of the random streams (StrokeRng::stream), one stream per purpose and layer.
enum : uint64_t { kJitterStream = 1, kOrderStream = 2 };

// Extent of each grid cell along an axis, cut at the image border, and the last position inside
// it: the upper bound is exclusive, so anchors stay a hair inside and cells and anchors one to one.
struct CellSpan {
    float lo, hi, last;
};

std::vector<CellSpan> cellSpans(int cells, float cellPx, int imagePx) {
    std::vector<CellSpan> spans;
    spans.reserve(size_t(cells));
    for (int i = 0; i < cells; ++i) {
        const float lo = float(i) * cellPx, hi = std::min(float(i + 1) * cellPx, float(imagePx));
        spans.push_back({lo, hi, std::nextafter(hi, lo)});
    }
    return spans;
}

}  // namespace

std::vector<GridAnchor> gridAnchors(int width, int height, const LayerParams& layer, const DetailMap* detail,
                                    float jitter, uint64_t seed, int layerIndex) {
    const int cols = std::max(1, int(std::ceil(float(width) / layer.cellPx)));
    const int rows = std::max(1, int(std::ceil(float(height) / layer.cellPx)));
    StrokeRng rng = StrokeRng::stream(seed, kJitterStream, uint64_t(layerIndex));
    const float reach = jitter * layer.cellPx;
    std::vector<GridAnchor> anchors;
    anchors.reserve(size_t(cols) * size_t(rows));
    const std::vector<CellSpan> xs = cellSpans(cols, layer.cellPx, width), ys = cellSpans(rows, layer.cellPx, height);
    for (int y = 0; y < rows; ++y) {
        const CellSpan& sy = ys[size_t(y)];
        for (int x = 0; x < cols; ++x) {
            const CellSpan& sx = xs[size_t(x)];
            // Drawn for every cell, eligible or not, so one cell's jitter never depends on
            // another cell's detail class.
            float jx = (2.f * rng.uniform01() - 1.f) * reach;
            float jy = (2.f * rng.uniform01() - 1.f) * reach;
            glm::vec2 centre{0.5f * (sx.lo + sx.hi), 0.5f * (sy.lo + sy.hi)};
            if (detail && detail->width > 0 && detail->atPixel(centre) < layer.minDetail) continue;
            glm::vec2 p{std::clamp(centre.x + jx, sx.lo, sx.last), std::clamp(centre.y + jy, sy.lo, sy.last)};
            anchors.push_back({p, x, y});
        }
    }
    // Fisher-Yates with our own generator: a seeded random painting order.
    StrokeRng order = StrokeRng::stream(seed, kOrderStream, uint64_t(layerIndex));
    for (size_t i = anchors.size(); i > 1; --i) std::swap(anchors[i - 1], anchors[order.below(uint32_t(i))]);
    return anchors;
}

}  // namespace impasto
