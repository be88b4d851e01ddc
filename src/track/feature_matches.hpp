// Matched feature points of two consecutive frames (Chen 2011 §3.2.2), as plain data so that stroke
// code can warp with them without depending on OpenCV or Vulkan.
#pragma once

#include <vector>

#include <glm/vec2.hpp>

namespace impasto {

struct FeatureMatches {
    std::vector<glm::vec2> previous;  // previous[i] in the previous frame ...
    std::vector<glm::vec2> current;   // ... is current[i] in this frame (pixels, same length)
    int previousCorners = 0;          // corners detected in the previous frame
    int currentCorners = 0;           // ... and in this one
    // While tracking is lost (FeatureTracker::track with minMatches): the matches between this frame and
    // the one just before it, where `previous` comes from the older frame the anchors sit on.
    int matchesWithPrevious = 0;
};

}  // namespace impasto
