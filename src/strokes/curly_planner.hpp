// All curly strokes of one still frame, layer by layer, coarse to fine (Chen 2011 §3, §3.2.1,
// §3.3). Frames after the first move their anchors instead (§3.2); this plans from scratch.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "base/params.hpp"
#include "field/tensor_pyramid.hpp"
#include "strokes/bspline.hpp"
#include "strokes/coverage_grid.hpp"
#include "strokes/curly_tracer.hpp"
#include "strokes/stroke.hpp"

namespace impasto {

// The painter draws a stroke's centre line with a fully opaque core out to 0.7 of the half-width
// (caps included; narrower across a quad's chord on a bend, see markPainted). A coverage cell
// counts as painted when its centre is within the painted radius of the centre line: 0.6 of the
// half-width, shrunk where needed so that every pixel centre of the cell still lies inside the
// opaque core.
inline constexpr float kCoverageCellPx = 2.f;
inline constexpr float kPaintedCoreFraction = 0.6f;
inline constexpr float kOpaqueCoreFraction = 0.7f;
// An anchor is skipped when its own coverage cell is painted and at least this share of its
// layer cell is too: the stroke would mostly repaint what this layer already covers.
inline constexpr float kSkipPaintedShare = 0.8f;

struct PlanStats {
    std::vector<int> anchorsPerLayer;        // grid anchors in cells with enough detail
    std::vector<int> skippedPaintedPerLayer;  // ... of which were skipped as already painted
    std::vector<int> strokesPerLayer;        // strokes planned, gap fills included
    std::vector<int> controlPointsPerLayer;
    int gapFillStrokes = 0;                  // extra coarse strokes that closed coverage holes
    std::array<int, TraceResult::kStopReasonCount> stopReasons{};  // indexed by StopReason
    bool coarseCoverageComplete = false;     // every coverage cell marked after layer 0
    // Video frames after the first (Chen 2011 §3.2): what happened to the strokes carried over.
    int carriedStrokes = 0;      // carried over at their warped anchors
    int reshapedStrokes = 0;     // ... of which no longer fitted: re-traced and blended (§3.4), or cut back
    int bornStrokes = 0;         // new grid anchors where the layer had become sparse
    int retiredOutOfFrame = 0;   // anchors that left the frame
    int retiredDensity = 0;      // crowding an older stroke (over-dense regions)
    int retiredDetail = 0;       // finer-layer strokes whose region lost its detail
};

// The polyline the painter draws for these control points (params.tessellation picks fixed or
// adaptive sampling), written into `out`.
void strokeCentreLine(const std::vector<glm::vec2>& controls, const CurlyParams& params,
                      std::vector<CurveSample>& out);

// Radius around the centre line within which a stroke of `widthPx` surely paints a coverage
// cell's every pixel centre (see kPaintedCoreFraction), where its quad is `narrowing` (<= 1) of its
// width across the chord.
float paintedRadius(float widthPx, float coverageCellPx = kCoverageCellPx, float narrowing = 1.f);

// Marks what a stroke of `widthPx` drawn along `line` surely paints: each segment's cells within its
// painted radius. A quad's ends run along its samples' normals, so on a bend it is narrower across
// its chord than the stroke's width, by the cosine of the angle between each end's tangent and the
// chord: the radius shrinks by as much.
void markPainted(CoverageGrid& grid, const std::vector<CurveSample>& line, float widthPx);

// Plans every stroke of a still frame. `rgb8`: CV_8UC3 RGB (CV_8UC4 RGBA also accepted).
// `detail`: one map per layer; a missing one leaves that layer unrestricted. Layer 0 is
// completed so that no pixel stays outside the opaque core of some coarse stroke. Output:
// layers coarse to fine, each in its seeded random anchor order (gap fills last), ids 0, 1, ...
// in that order, so the painter draws the vector as it is, later strokes over earlier ones.
// Same inputs and seed, same strokes on every platform.
std::vector<Stroke> planCurlyStrokes(const cv::Mat& rgb8, const TensorPyramid& field,
                                     const std::vector<DetailMap>& detail,
                                     const CurlyParams& params, uint64_t seed,
                                     PlanStats* stats = nullptr);

}  // namespace impasto
