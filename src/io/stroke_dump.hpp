// --dump-strokes: one CSV per frame, header `id,layer,x,y` (DESIGN.md): the stable stroke id, its
// layer and its anchor in pixels of that frame (curly: the first control point C0). Curly strokes also get
// DIR/shapes_00000.csv, header `id,layer,change,opacity,width,r,g,b,points`, in draw order: what the frame did
// to the stroke (toString(StrokeChange)), its opacity, width in px, colour in [0,1] and control points as
// `x y;x y;...`, for `impasto eval --explain`.
#pragma once

#include <string>
#include <vector>

#include "strokes/impressionist_stroke.hpp"
#include "strokes/stroke.hpp"

namespace impasto {

std::string strokeDumpPath(const std::string& dir, int frameIndex);    // DIR/strokes_00000.csv
std::string strokeShapesPath(const std::string& dir, int frameIndex);  // DIR/shapes_00000.csv
// Make the folder first with prepareOutputFolder (io/atomic_file.hpp).
void writeStrokeDump(const std::string& dir, int frameIndex, const std::vector<Stroke>& strokes);
// Impressionist strokes: one layer (0), x,y the stroke's centre.
void writeStrokeDump(const std::string& dir, int frameIndex, const std::vector<ImpressionistStroke>& strokes);

}  // namespace impasto
