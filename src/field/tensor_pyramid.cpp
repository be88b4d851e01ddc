#include "field/tensor_pyramid.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace impasto {

glm::vec2 TensorPyramid::tensorAt(int level, glm::vec2 px) const {
    const TensorLevel& l = levels[size_t(std::clamp(level, 0, int(levels.size()) - 1))];
    // Region centres sit at (i + 0.5) * regionPx.
    float fx = px.x / l.regionPx - 0.5f, fy = px.y / l.regionPx - 0.5f;
    float x0f = std::floor(fx), y0f = std::floor(fy);
    float tx = fx - x0f, ty = fy - y0f;
    int x0 = std::clamp(int(x0f), 0, l.width - 1), x1 = std::clamp(int(x0f) + 1, 0, l.width - 1);
    int y0 = std::clamp(int(y0f), 0, l.height - 1), y1 = std::clamp(int(y0f) + 1, 0, l.height - 1);
    glm::vec2 top = l.at(x0, y0) * (1 - tx) + l.at(x1, y0) * tx;
    glm::vec2 bottom = l.at(x0, y1) * (1 - tx) + l.at(x1, y1) * tx;
    return top * (1 - ty) + bottom * ty;
}

glm::vec2 strokeDirectionOf(glm::vec2 t) {
    const float r2 = glm::dot(t, t);
    if (r2 < 1e-20f) return {1.f, 0.f};
    // The gradient direction (cos theta, sin theta), theta = atan2(b, a) / 2, without the arc tangent,
    // sine and cosine (a tenth of the tracer's instructions): by the half-angle formulas it lies along
    // (r + a, b), and for a < 0 along (b, r - a) (the same line, without r + a's cancellation), signed
    // so that cos theta >= 0 as atan2's theta in (-90, 90] degrees has it.
    const float r = std::sqrt(r2);
    const glm::vec2 half = t.x >= 0.f          ? glm::vec2(r + t.x, t.y)
                           : std::signbit(t.y) ? glm::vec2(-t.y, t.x - r)
                                               : glm::vec2(t.y, r - t.x);
    const glm::vec2 g = glm::normalize(half);
    return {-g.y, g.x};  // rotated by 90 degrees: along the edge
}

glm::vec2 TensorPyramid::strokeDirection(int level, glm::vec2 px) const {
    return strokeDirectionOf(tensorAt(level, px));
}

DetailClass DetailMap::atPixel(glm::vec2 px) const {
    int x = std::clamp(int(px.x / cellPx), 0, width - 1);
    int y = std::clamp(int(px.y / cellPx), 0, height - 1);
    return at(x, y);
}

float DetailMap::magnitudeAt(glm::vec2 px) const {
    if (width <= 0 || height <= 0) return 0.f;
    float fx = px.x / cellPx - 0.5f, fy = px.y / cellPx - 0.5f;
    float x0f = std::floor(fx), y0f = std::floor(fy);
    float tx = fx - x0f, ty = fy - y0f;
    int x0 = std::clamp(int(x0f), 0, width - 1), x1 = std::clamp(int(x0f) + 1, 0, width - 1);
    int y0 = std::clamp(int(y0f), 0, height - 1), y1 = std::clamp(int(y0f) + 1, 0, height - 1);
    auto m = [&](int x, int y) { return meanMagnitude[size_t(y) * width + x]; };
    return (m(x0, y0) * (1 - tx) + m(x1, y0) * tx) * (1 - ty) + (m(x0, y1) * (1 - tx) + m(x1, y1) * tx) * ty;
}

}  // namespace impasto
