#include "strokes/stroke_reshape.hpp"

#include <algorithm>

#include <glm/geometric.hpp>

namespace impasto {

std::vector<glm::vec2> resamplePolyline(const std::vector<glm::vec2>& points, size_t n) {
    if (points.empty() || n == 0) return {};
    std::vector<float> arc(points.size(), 0.f);
    for (size_t i = 1; i < points.size(); ++i) arc[i] = arc[i - 1] + glm::distance(points[i - 1], points[i]);
    const float total = arc.back();
    std::vector<glm::vec2> out(n, points.front());
    if (n == 1 || total <= 0.f) return out;
    size_t seg = 1;
    for (size_t k = 0; k < n; ++k) {
        float s = total * float(k) / float(n - 1);
        while (seg + 1 < points.size() && arc[seg] < s) ++seg;
        float len = arc[seg] - arc[seg - 1];
        float t = len > 0.f ? std::clamp((s - arc[seg - 1]) / len, 0.f, 1.f) : 0.f;
        out[k] = points[seg - 1] + (points[seg] - points[seg - 1]) * t;
    }
    out.back() = points.back();
    return out;
}

std::vector<glm::vec2> blendShapes(const std::vector<glm::vec2>& previous, const std::vector<glm::vec2>& current,
                                   float previousWeight) {
    if (previous.empty()) return current;
    if (current.empty()) return previous;
    size_t n = std::max<size_t>(2, std::max(previous.size(), current.size()));
    auto a = resamplePolyline(previous, n), b = resamplePolyline(current, n);
    std::vector<glm::vec2> out(n);
    for (size_t i = 0; i < n; ++i) out[i] = a[i] * previousWeight + b[i] * (1.f - previousWeight);
    return out;
}

}  // namespace impasto
