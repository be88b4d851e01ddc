// The motion a whole frame shares (a camera's pan, zoom or roll), measured from tracked features.
#pragma once

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "track/feature_matches.hpp"

namespace impasto {

// Where the 2x3 map `a` takes point p.
inline glm::vec2 mapPoint(const cv::Matx23f& a, glm::vec2 p) {
    return {a(0, 0) * p.x + a(0, 1) * p.y + a(0, 2), a(1, 0) * p.x + a(1, 1) * p.y + a(1, 2)};
}

struct DominantMotion {
    cv::Matx23f affine{1, 0, 0, 0, 1, 0};  // maps a point of the previous frame into the current one
    size_t inliers = 0;                    // matches within the fit's tolerance; 0 when it failed
};

// An affine map fitted by least squares to the matches' displacements, refitted three times without
// those far from the fit before (moving objects, mismatches). Tracked features are accurate to hundredths of
// a pixel where a dense flow's pixels are off by tenths, and the fit averages hundreds of them, so a
// camera moving far slower than the dense flow's noise is still measured. The identity (inliers 0)
// when fewer than minMatches matches, or fewer than half of them, agree.
DominantMotion dominantMotion(const FeatureMatches& matches, cv::Size frame, int minMatches);

}  // namespace impasto
