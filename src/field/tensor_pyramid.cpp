#include "field/tensor_pyramid.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "base/cpu_features.hpp"
#include "base/float_to_int.hpp"

namespace impasto {

namespace {

// The region coordinates of px (region centres sit at (i + 0.5) * regionPx).
glm::vec2 regionAt(const TensorLevel& level, glm::vec2 px) {
    return {px.x / level.regionPx - 0.5f, px.y / level.regionPx - 0.5f};
}

}  // namespace

glm::vec2 TensorLevel::tensorAt(glm::vec2 px) const {
    const glm::vec2 f = regionAt(*this, px);
    const int xf = floorToInt(f.x), yf = floorToInt(f.y);
    float tx = f.x - float(xf), ty = f.y - float(yf);
    int x0 = std::clamp(xf, 0, width - 1), x1 = std::clamp(xf + 1, 0, width - 1);
    int y0 = std::clamp(yf, 0, height - 1), y1 = std::clamp(yf + 1, 0, height - 1);
    const glm::vec2* r0 = tensor.data() + size_t(y0) * size_t(width);
    const glm::vec2* r1 = tensor.data() + size_t(y1) * size_t(width);
    glm::vec2 top = r0[x0] * (1 - tx) + r0[x1] * tx;
    glm::vec2 bottom = r1[x0] * (1 - tx) + r1[x1] * tx;
    return top * (1 - ty) + bottom * ty;
}

void TensorLevel::prefetch(glm::vec2 px) const {
    const glm::vec2 f = regionAt(*this, px);
    const int x0 = std::clamp(floorToInt(f.x), 0, width - 1), y0 = std::clamp(floorToInt(f.y), 0, height - 1);
    const glm::vec2* r0 = tensor.data() + size_t(y0) * size_t(width) + size_t(x0);
    prefetchLine(r0);
    prefetchLine(y0 + 1 < height ? r0 + width : r0);
}

glm::vec2 halfAngleDirection(glm::vec2 v) {
    const float r2 = glm::dot(v, v);
    if (r2 < 1e-20f) return {1.f, 0.f};
    // By the half-angle formulas the direction lies along (r + a, b), and for a < 0 along (b, r - a) (the
    // same line, without r + a's cancellation), signed so that cos theta >= 0 as atan2's theta in
    // (-90, 90] degrees has it (a signed zero b included). The arc tangent, sine and cosine it spares
    // would be a tenth of the curly tracer's instructions.
    const float r = std::sqrt(r2);
    const glm::vec2 half = v.x >= 0.f          ? glm::vec2(r + v.x, v.y)
                           : std::signbit(v.y) ? glm::vec2(-v.y, v.x - r)
                                               : glm::vec2(v.y, r - v.x);
    return glm::normalize(half);
}

glm::vec2 strokeDirectionOf(glm::vec2 t) {
    // The gradient direction (cos theta, sin theta), theta = atan2(b, a) / 2, rotated by 90 degrees:
    // along the edge.
    if (glm::dot(t, t) < 1e-20f) return {1.f, 0.f};
    const glm::vec2 g = halfAngleDirection(t);
    return {-g.y, g.x};
}

glm::vec2 TensorPyramid::strokeDirection(int index, glm::vec2 px) const {
    return strokeDirectionOf(tensorAt(index, px));
}

float DetailMap::magnitudeAt(glm::vec2 px) const {
    if (width <= 0 || height <= 0) return 0.f;
    float fx = px.x / cellPx - 0.5f, fy = px.y / cellPx - 0.5f;
    const int xf = floorToInt(fx), yf = floorToInt(fy);
    float tx = fx - float(xf), ty = fy - float(yf);
    int x0 = std::clamp(xf, 0, width - 1), x1 = std::clamp(xf + 1, 0, width - 1);
    int y0 = std::clamp(yf, 0, height - 1), y1 = std::clamp(yf + 1, 0, height - 1);
    const float* r0 = meanMagnitude.data() + size_t(y0) * size_t(width);
    const float* r1 = meanMagnitude.data() + size_t(y1) * size_t(width);
    return (r0[x0] * (1 - tx) + r0[x1] * tx) * (1 - ty) + (r1[x0] * (1 - tx) + r1[x1] * tx) * ty;
}

DetailMap detailMapFromSums(const float* sums, size_t stride, uint32_t width, uint32_t height, uint32_t cellPx,
                            const FieldParams& params) {
    DetailMap m;
    m.width = int((width + cellPx - 1) / cellPx);
    m.height = int((height + cellPx - 1) / cellPx);
    m.cellPx = float(cellPx);
    m.cls.resize(size_t(m.width) * size_t(m.height));
    m.meanMagnitude.resize(m.cls.size());
    for (int y = 0; y < m.height; ++y) {
        const uint32_t h = std::min(cellPx, height - uint32_t(y) * cellPx);
        for (int x = 0; x < m.width; ++x) {
            const size_t i = size_t(y) * size_t(m.width) + size_t(x);
            const uint32_t w = std::min(cellPx, width - uint32_t(x) * cellPx);
            const float mean = sums[i * stride] / float(w * h);
            m.meanMagnitude[i] = mean;
            m.cls[i] = mean >= params.detailHigh     ? DetailClass::High
                       : mean >= params.detailMiddle ? DetailClass::Middle
                                                     : DetailClass::Textureless;
        }
    }
    return m;
}

}  // namespace impasto
