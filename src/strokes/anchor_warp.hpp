// Moving stroke anchors from the previous frame into the current one with matched feature points:
// barycentric coordinates in the triangle of nearby matches, carried over to the matches' new
// positions (Chen 2011 §3.2.3, eq. 7-12), with fallbacks where no good triangle exists.
#pragma once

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
    int warped = 0;               // barycentric warp in a triangle of matches (eq. 7-12)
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

// Each anchor of the previous frame, moved into the current frame (same order and length).
std::vector<glm::vec2> warpAnchors(const std::vector<glm::vec2>& anchors, const FeatureMatches& m,
                                   WarpStats* stats = nullptr, const WarpParams& params = {});

}  // namespace impasto
