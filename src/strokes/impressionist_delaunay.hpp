// The Delaunay bookkeeping of Litwinowicz 1997 §3.C: triangulate the stroke centres plus the image
// corners (and guard vertices along the frame sides), refine until no triangle is larger than the area
// bound (or, beyond the paper, no gap between strokes wider than a radius), list the edges whose end
// points are strokes (for the closeness test), and say which strokes the mesh does not need.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>

#include "strokes/delaunay_mesh.hpp"

namespace impasto {

struct DelaunayRefinement {
    std::vector<glm::vec2> added;  // new vertices, in insertion order (they become new strokes)
    // Edges between points: index i < n is points[i], n + k is added[k]. Corners are left out. Two input
    // points at one position give a zero-length edge between them.
    std::vector<std::pair<int, int>> edges;
    int rounds = 0;  // refinement rounds that added something
    bool keptMesh = false;  // StrokeMesh::refine moved the last frame's mesh (else it made one afresh)
    // Per point (indexed as in edges), when RefineRules::redundantFraction > 0: 1 where removing that
    // point alone would leave every re-triangulated triangle in its place within redundantFraction of
    // the bound that applies to it (RefineRules), so the point is not needed for coverage. 0 for points
    // on the hull, on a corner or guard vertex, or sharing a vertex with another point.
    std::vector<char> removable;
    // Per point (indexed as in edges): its vertex in the StrokeMesh, for the next frame's refine; -1 when
    // it shares another point's vertex or lies on a corner or guard vertex.
    std::vector<int> vertex;
};

// When a triangle of the mesh is too large and gets a new vertex.
struct RefineRules {
    // §3.C: the paper's bound on triangle areas. For every triangle when maxRadius is 0; otherwise only for
    // the triangles touching a corner or guard vertex of the frame (those are not strokes, so a triangle's
    // circle says nothing about how far its area lies from the nearest stroke).
    float maxArea = 2.f;
    // Beyond the paper (0 = off): the bound on the circumradius of a triangle of three strokes, i.e. on
    // the radius of the largest circle free of stroke centres, how far a pixel can lie from every centre.
    float maxRadius = 0.f;
    // > 0: also work out DelaunayRefinement::removable, for bounds scaled by this (radii by it, areas by
    // its square).
    float redundantFraction = 0.f;
    int maxRounds = 64;
    // The mesh's lattice (DelaunayMesh), in sites a pixel; every test above reads the vertices' sites. A
    // sixteenth of a pixel is far below the gaps and distances the rules bound, and a still camera's
    // shared-motion estimate, which moves every centre by a few thousandths of a pixel a frame, then
    // leaves most vertices on their sites, where a kept mesh (StrokeMesh) has nothing to redo.
    float latticePerPx = 16.f;
};

// §3.C ("subdivided so that there are no triangles with an area larger than maximum supplied area"):
// each round puts a vertex at the circumcentre (pulled onto the frame border when outside) of every
// triangle too large by `rules`; Delaunay insertion re-triangulates only around the new vertex, so the next
// round checks only triangles touching the round's new vertices. Points must lie in [0, width] x [0, height].
// Points go into the DelaunayMesh in Morton order: its point location walks from the last triangle, so
// spatially sorted input costs a few steps a point. Points on one lattice site (RefineRules::latticePerPx) share
// a vertex.
// `beside`, when given, is called once with the result whose added points and edges are final, on one
// thread while the others work out `removable` (which it must not read): work that needs the edges but
// not the flags overlaps them.
DelaunayRefinement refineMesh(const std::vector<glm::vec2>& points, int width, int height, const RefineRules& rules,
                              const std::function<void(const DelaunayRefinement&)>& beside = {});

// refineMesh's mesh kept from one frame to the next. The strokes ride the flow, so most of a frame's
// triangulation is the last one's: moving its vertices (Lawson's flips where an edge stops being
// Delaunay), taking out the strokes that went and putting in the points that came cost a fraction of
// triangulating anew; the split test starts from the triangles that changed. The result is refineMesh's
// of the same points but for the order of the edge list and, of two points on one lattice site, which
// one has the vertex (the one that had it, where refineMesh takes the first inserted).
class StrokeMesh {
public:
    // Past this step of the median centre since the last frame, the mesh is made afresh (refine()).
    static constexpr float kMostMedianStepPx = 0.5f;

    StrokeMesh(int width, int height);
    // refineMesh of this frame's points, where vertices[i] is the vertex the last refine gave points[i]
    // (DelaunayRefinement::vertex) or -1. The strokes' vertices no point names are taken out. With no
    // vertices, other rules' guard spacing or lattice, or most points moved far, the mesh is made afresh.
    DelaunayRefinement refine(const std::vector<glm::vec2>& points, const std::vector<int>& vertices,
                              const RefineRules& rules,
                              const std::function<void(const DelaunayRefinement&)>& beside = {});

private:
    int width_, height_;
    std::optional<DelaunayMesh> mesh_;
    float guardStep_ = 0.f, lattice_ = 0.f;  // the rules' guard spacing and lattice the mesh was made for
    int firstStroke_ = 0;     // vertices below it are the corners and guards
    std::vector<int> owner_;  // per vertex: its point this frame (n + k for added[k]), -1 for none
    std::vector<char> removable_;  // per stroke vertex: its removable flag, kept while its star is
};

// The order refineMesh inserts the points in: by insertionKey (its round, then Morton order), equal keys by
// index, as std::sort of (key, index) pairs would give, by a stable radix sort of the keys' 34 bits.
uint64_t insertionKey(int index, glm::vec2 point);
std::vector<int> insertionOrder(const std::vector<glm::vec2>& points);

// The paper's rule alone: refineMesh with only the area bound.
DelaunayRefinement refineByArea(const std::vector<glm::vec2>& points, int width, int height, float maxArea,
                                int maxRounds = 64);

// What removing one vertex would leave: the triangles of the Delaunay triangulation of the cavity, whose
// corners are the vertex's neighbours `ring` in order around it (after Devillers 1999: repeatedly cut the
// convex ear whose circumcircle has the greatest power |centre - o|² - R² with respect to the removed
// vertex `centre`, i.e. the circle that reaches least far past it, which holds no other vertex of the ring).
struct RemovalCost {
    float maxArea;           // the largest of those triangles
    float maxStrokeRadius;   // the largest circumradius among those whose three corners are strokes
    float maxBorderArea;     // the largest among those with a corner that is not a stroke (0 if none)
};
// ringIsStroke: per ring vertex, empty = all strokes. All +infinity when the ring has no convex ear.
RemovalCost removalCost(glm::vec2 centre, const std::vector<glm::vec2>& ring, const std::vector<char>& ringIsStroke = {});

}  // namespace impasto
