#include "strokes/stroke_reshape.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace impasto {
namespace {

// A polyline measured by arc length: point(s) for any s >= 0, continuing straight past its end
// (so a longer blend partner can be matched point for point).
class ArcCurve {
public:
    explicit ArcCurve(const std::vector<glm::vec2>& points) : points_(points), arc_(points.size(), 0.f) {
        for (size_t i = 1; i < points.size(); ++i) arc_[i] = arc_[i - 1] + glm::distance(points[i - 1], points[i]);
    }
    float length() const { return arc_.empty() ? 0.f : arc_.back(); }

    glm::vec2 point(float s) const {
        if (points_.size() < 2 || length() <= 0.f) return points_.empty() ? glm::vec2(0.f) : points_.front();
        if (s >= length()) {
            size_t n = points_.size();
            glm::vec2 d = points_[n - 1] - points_[n - 2];
            float len = glm::length(d);
            return points_.back() + (len > 0.f ? d / len : glm::vec2(0.f)) * (s - length());
        }
        size_t i = size_t(std::upper_bound(arc_.begin(), arc_.end(), s) - arc_.begin());
        i = std::clamp<size_t>(i, 1, points_.size() - 1);
        float seg = arc_[i] - arc_[i - 1];
        float t = seg > 0.f ? (s - arc_[i - 1]) / seg : 0.f;
        return points_[i - 1] + (points_[i] - points_[i - 1]) * t;
    }

private:
    const std::vector<glm::vec2>& points_;
    std::vector<float> arc_;
};

}  // namespace

std::vector<glm::vec2> resamplePolyline(const std::vector<glm::vec2>& points, size_t n) {
    if (points.empty() || n == 0) return {};
    ArcCurve curve(points);
    std::vector<glm::vec2> out(n, points.front());
    if (n == 1 || curve.length() <= 0.f) return out;
    for (size_t k = 0; k < n; ++k) out[k] = curve.point(curve.length() * float(k) / float(n - 1));
    out.back() = points.back();
    return out;
}

std::vector<glm::vec2> blendShapes(const std::vector<glm::vec2>& previous, const std::vector<glm::vec2>& current,
                                   float previousWeight, float tolerancePx) {
    if (previous.empty()) return current;
    if (current.empty()) return previous;
    ArcCurve a(previous), b(current);
    const size_t n = std::max<size_t>(2, std::max(previous.size(), current.size()));
    const float length = previousWeight * a.length() + (1.f - previousWeight) * b.length();

    // How far apart the two shapes are along the length they share; a difference in length alone
    // is handled by `length`, and must not count as a change of shape.
    float w = previousWeight;
    if (tolerancePx > 0.f) {
        const float common = std::min(a.length(), b.length());
        float d = 0.f;
        for (size_t k = 0; k < n; ++k) {
            float s = common * float(k) / float(n - 1);
            d += glm::distance(a.point(s), b.point(s));
        }
        float x = d / float(n) / tolerancePx;
        w += (1.f - w) * std::exp(-x * x);
    }
    std::vector<glm::vec2> out(n);
    for (size_t k = 0; k < n; ++k) {
        float s = length * float(k) / float(n - 1);
        out[k] = a.point(s) * w + b.point(s) * (1.f - w);
    }
    return out;
}

float polylineLength(const std::vector<glm::vec2>& points) {
    float total = 0.f;
    for (size_t i = 1; i < points.size(); ++i) total += glm::distance(points[i - 1], points[i]);
    return total;
}

std::vector<glm::vec2> extendShape(const std::vector<glm::vec2>& previous, const std::vector<glm::vec2>& current,
                                   float length) {
    if (previous.empty()) return current;
    ArcCurve a(previous), b(current);
    if (length <= a.length() || b.length() <= a.length()) return previous;
    length = std::min(length, b.length());
    std::vector<glm::vec2> out = previous;
    const glm::vec2 shift = previous.back() - b.point(a.length());
    // The fresh trace's own control points beyond the joint, then its point at `length`.
    for (size_t i = 1; i < current.size(); ++i) {
        float s = polylineLength({current.begin(), current.begin() + long(i) + 1});
        if (s > a.length() && s < length) out.push_back(current[i] + shift);
    }
    out.push_back(b.point(length) + shift);
    return out;
}

}  // namespace impasto
