// Chen 2011 §3.4: a surviving stroke is traced afresh at its warped anchor and blended with its
// previous shape, so its form changes gently from frame to frame.
#pragma once

#include <vector>

#include <glm/vec2.hpp>

namespace impasto {

// n points spaced evenly by arc length along the polyline, both ends kept (n >= 2; a polyline of
// one point, or of no length, repeats its first point).
std::vector<glm::vec2> resamplePolyline(const std::vector<glm::vec2>& points, size_t n);

// Chen 2011 §3.4: both shapes sampled at the same arc lengths (the larger control-point count,
// over the blended length pw * Lprev + (1 - pw) * Lcur) and averaged point by point:
// w * previous + (1 - w) * current. Shape and length blend apart, so a trace that only stops
// earlier or later changes the length, not the form. w is previousWeight (pw) when the shapes
// differ clearly over their common length, rising smoothly to 1 as their mean distance d falls
// below `tolerancePx` (w = pw + (1 - pw) exp(-(d/tol)²)): sensor noise leaves the carried form
// alone. tolerancePx = 0 is the paper's plain average.
std::vector<glm::vec2> blendShapes(const std::vector<glm::vec2>& previous, const std::vector<glm::vec2>& current,
                                   float previousWeight, float tolerancePx = 0.f);

// A carried shape that still fits, grown along the fresh trace that reaches further: the previous
// shape up to its own length, then the part of `current` beyond that length (moved to join on),
// up to `length` in all. Strokes may lengthen while they fit, so no stroke shrinks for good after
// one frame in which it had to.
std::vector<glm::vec2> extendShape(const std::vector<glm::vec2>& previous, const std::vector<glm::vec2>& current,
                                   float length);

float polylineLength(const std::vector<glm::vec2>& points);

}  // namespace impasto
