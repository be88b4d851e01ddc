// Moving stroke anchors from the previous frame into the current one with matched feature points:
// barycentric coordinates in a triangle of nearby matches, carried over to the matches' new
// positions (Chen 2011 §3.2.3, eq. 7-12), with fallbacks where no good triangle exists.
//
// The triangle: the one of a Delaunay triangulation of the matches that holds the point. The paper
// takes the three nearest matches; their triangle often does not hold the point (it then
// extrapolates), and the nearest three change from point to point, so two control points of one
// stroke can move by different affine maps and the stroke tears. A Delaunay triangle's corners are
// the point's natural neighbours, it holds the point, and the warp the mesh gives is one piecewise-
// affine map, continuous: neighbouring points stay neighbours. The mesh covers a box around the
// matches and the anchors, with a ring of vertices on the box's sides that move as the nearest-
// matches rule (below) moves points there: between the matches' hull and the box the warp blends
// the hull's edge with that extrapolation. It is both more accurate than the nearest-matches rule on
// tracked matches under a known camera step (tests/strokes_anchor_warp_test.cpp) and cheaper
// (bench/cpu_stages.sh --callgrind; the figures are in bench/README.md).
#pragma once

#include <array>
#include <optional>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "track/feature_matches.hpp"

namespace impasto {

struct WarpParams {
    int neighbours = 8;                    // k nearest matches searched for a triangle / fitted by the fallback
    float degenerateAreaFraction = 0.05f;  // a triangle below this share of the equilateral area is degenerate
    float minBarycentric = -0.5f;          // extrapolating further than this uses the similarity fallback
};

// How each anchor was moved.
struct WarpStats {
    int warped = 0;               // barycentric warp in a triangle of matches (eq. 7-12), of which
    int inMesh = 0;               //   in the mesh (matches and ring), the rest by the nearest matches
    int fallbackSimilarity = 0;   // least-squares similarity of the k nearest matches
    int fallbackTranslation = 0;  // median displacement
    int kept = 0;                 // no matches at all: left where it was
};

// Barycentric coordinates (u, v, w) of p in the triangle p1 p2 p3 by Chen 2011 eq. 10-12;
// nullopt when det T is zero.
std::optional<glm::dvec3> barycentric(glm::dvec2 p, glm::dvec2 p1, glm::dvec2 p2, glm::dvec2 p3);

// True when the triangle's area is below areaFraction x the area of an equilateral triangle whose
// side is the mean side of this one (collinear, coincident or needle-thin triples).
bool nearlyDegenerate(glm::dvec2 p1, glm::dvec2 p2, glm::dvec2 p3, double areaFraction);

// Each anchor of the previous frame, moved into the current frame (same order and length): in the
// mesh where it holds the anchor, else by warpByNearestMatches. The mesh covers a box around the
// matches and the anchors, though no further than the matches' bounding box grown by its longer side
// (at least 16 px); its sides carry a ring of vertices that warpByNearestMatches moves.
std::vector<glm::vec2> warpAnchors(const std::vector<glm::vec2>& anchors, const FeatureMatches& m,
                                   WarpStats* stats = nullptr, const WarpParams& params = {});

// One triangle of the mesh warpAnchors moves anchors in: its corners in the previous frame and where
// the warp takes them. ring: a corner is on the box's ring, not at a match; sliver: too thin to warp
// in (its anchors go to warpByNearestMatches instead).
struct WarpTriangle {
    std::array<glm::vec2, 3> previous, current;
    bool ring = false, sliver = false;
};

// The mesh warpAnchors builds for these anchors and matches (its debug view); empty where it builds
// none (fewer than three matches, a match not finite, or a box too large for the mesh).
std::vector<WarpTriangle> warpMesh(const std::vector<glm::vec2>& anchors, const FeatureMatches& m,
                                   const WarpParams& params = {});

// The nearest-matches rule alone: each anchor by the best triangle of its k nearest matches (the
// three nearest when they hold it, else the holding one of least rank sum, else the one that
// extrapolates least, down to minBarycentric), else a similarity fitted to them.
std::vector<glm::vec2> warpByNearestMatches(const std::vector<glm::vec2>& anchors, const FeatureMatches& m,
                                            WarpStats* stats = nullptr, const WarpParams& params = {});

}  // namespace impasto
