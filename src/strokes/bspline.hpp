// The curly stroke's centre line: a uniform cubic B-spline over the traced control points with
// triple end knots, and its tessellation into the subcurves the painter draws as quads.
// Chen 2011 §3.3.
#pragma once

#include <vector>

#include <glm/vec2.hpp>

namespace impasto {

// C0..Cn -> C0,C0,C0,C1..C(n-1),Cn,Cn,Cn (n + 5 points, n + 2 segments). Tripling the end points
// makes the curve start at C0 and end at Cn. For n = 0 this is C0 five times (two segments).
// An empty input gives an empty output.
std::vector<glm::vec2> paddedControlPoints(const std::vector<glm::vec2>& controls);

// Number of segments of the padded spline of `controlCount` control points (n + 2, or 0).
inline int segmentCount(size_t controlCount) { return controlCount == 0 ? 0 : int(controlCount) + 1; }

// Point of segment `segment` (0 .. padded.size() - 4) at t in [0, 1].
glm::vec2 evaluateSegment(const std::vector<glm::vec2>& padded, int segment, float t);
// d/dt of the same; zero at both ends of the curve because of the triple knots.
glm::vec2 evaluateSegmentDerivative(const std::vector<glm::vec2>& padded, int segment, float t);

struct CurveSample {
    glm::vec2 position{0.f};
    glm::vec2 tangent{1.f, 0.f};  // unit; (1, 0) where the curve has no length to point along
    float arcLength = 0.f;        // pixels along the curve from C0
};

// Chen 2011 §3.3: samples at t = 0, 1/4, 1/2, 3/4 of every segment plus the end point,
// 4(n + 2) + 1 samples bounding 4(n + 2) subcurves. A single control point (n = 0) gives two
// identical samples instead, so that the painter still draws one zero-length quad (a round dab
// made of the two caps) rather than nothing. Empty input gives no samples.
std::vector<CurveSample> sampleFixed(const std::vector<glm::vec2>& controls);
void sampleFixed(const std::vector<glm::vec2>& controls, std::vector<CurveSample>& out);

// Fewer subcurves where the curve is straight: from a dense sampling, keeps only the samples
// needed so that every dropped sample lies within tolerancePx of the chord between its kept
// neighbours and no chord is longer than maxLengthPx. Both ends are always kept; a curve of no
// length (or n = 0) gives two identical samples, as sampleFixed does for n = 0.
std::vector<CurveSample> sampleAdaptive(const std::vector<glm::vec2>& controls, float tolerancePx,
                                        float maxLengthPx);
// Same, into `out` (cleared first), reusing its capacity and per-thread scratch: no allocation
// once the buffers have grown, for the planner's inner loop.
void sampleAdaptive(const std::vector<glm::vec2>& controls, float tolerancePx, float maxLengthPx,
                    std::vector<CurveSample>& out);

}  // namespace impasto
