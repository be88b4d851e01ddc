// Chen 2011 §3.4: a surviving stroke is traced afresh at its warped anchor and blended with its
// previous shape, so its form changes gently from frame to frame.
#pragma once

#include <vector>

#include <glm/vec2.hpp>

namespace impasto {

// n points spaced evenly by arc length along the polyline, both ends kept (n >= 2; a polyline of
// one point, or of no length, repeats its first point).
std::vector<glm::vec2> resamplePolyline(const std::vector<glm::vec2>& points, size_t n);

// Both shapes resampled to the larger control-point count, then averaged point by point:
// previousWeight * previous + (1 - previousWeight) * current.
std::vector<glm::vec2> blendShapes(const std::vector<glm::vec2>& previous, const std::vector<glm::vec2>& current,
                                   float previousWeight);

}  // namespace impasto
