// The Delaunay bookkeeping of Litwinowicz 1997 §3.C: triangulate the stroke centres plus the image
// corners (and guard vertices along the frame sides), refine until no triangle is larger than the area
// bound, and list the edges whose end
// points are strokes (for the closeness test).
#pragma once

#include <utility>
#include <vector>

#include <glm/vec2.hpp>

namespace impasto {

struct DelaunayRefinement {
    std::vector<glm::vec2> added;  // new vertices, in insertion order (they become new strokes)
    // Edges between points: index i < n is points[i], n + k is added[k]. Corners are left out. Two input
    // points at one position give a zero-length edge between them.
    std::vector<std::pair<int, int>> edges;
    int rounds = 0;  // refinement rounds that added something
};

// §3.C ("subdivided so that there are no triangles with an area larger than maximum supplied area"):
// each round puts a vertex at the circumcentre (pulled onto the frame border when outside) of every triangle larger
// than maxArea; Delaunay insertion
// re-triangulates only around the new vertex, so the next round checks only triangles touching the
// round's new vertices. Points must lie in [0, width] x [0, height].
// Points go into cv::Subdiv2D in Morton order: its point location walks from the last triangle, so
// spatially sorted input is ~20x faster than the drawing order.
DelaunayRefinement refineByArea(const std::vector<glm::vec2>& points, int width, int height, float maxArea,
                                int maxRounds = 64);

}  // namespace impasto
