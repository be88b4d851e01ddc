#include "strokes/grid_anchors.hpp"

#include <algorithm>
#include <cmath>

#include "strokes/rng.hpp"

namespace impasto {
namespace {

// Purposes of the random streams (StrokeRng::stream), one stream per purpose and layer.
enum : uint64_t { kJitterStream = 1, kOrderStream = 2 };

// Extent of grid cell i along an axis, cut at the image border.
void cellSpan(int i, float cellPx, int imagePx, float& lo, float& hi) {
    lo = float(i) * cellPx;
    hi = std::min(float(i + 1) * cellPx, float(imagePx));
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
            // The upper bounds are exclusive: stay a hair inside, so cells and anchors stay one to one.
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

}  // namespace impasto
