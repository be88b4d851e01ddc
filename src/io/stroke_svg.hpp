// --svg / --svg-dir: a frame's strokes as SVG paths, in painting order, one group (<g>) per layer, over
// a rectangle of the canvas colour, so that any SVG renderer paints a close likeness of the raster.
// Curly strokes: their uniform cubic B-spline with triple end knots (Chen 2011 §3.3), converted exactly
// into one cubic Bézier per segment, stroked at the stroke's width, colour and opacity with round caps
// (the brush's tips). Impressionist strokes: the clipped segment as drawn (drawnEnds), stroked at twice
// the radius with round caps, the antialiased line of Litwinowicz 1997 §3.A. Brush texture and relief
// are the raster's alone.
#pragma once

#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "base/params.hpp"
#include "strokes/impressionist_stroke.hpp"
#include "strokes/stroke.hpp"

namespace impasto {

// The Bézier control points (4 per segment, each segment's first equal to the last one's end) of the
// padded B-spline of C0..Cn: B0 = (P0 + 4 P1 + P2) / 6, B1 = (2 P1 + P2) / 3, B2 = (P1 + 2 P2) / 3,
// B3 = (P1 + 4 P2 + P3) / 6 of each run of four padded points.
std::vector<glm::vec2> bezierSegments(const std::vector<glm::vec2>& controls);

std::string curlySvg(int width, int height, glm::vec3 canvas, const std::vector<Stroke>& strokes,
                     const std::vector<LayerParams>& layers);
std::string impressionistSvg(int width, int height, glm::vec3 canvas, const std::vector<ImpressionistStroke>& strokes,
                             const ImpressionistParams& params);

// DIR/strokes_00000.svg
std::string strokeSvgPath(const std::string& dir, int frameIndex);

}  // namespace impasto
