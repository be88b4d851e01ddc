// What painting one frame produces, for files, dumps, timings and debug views.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "field/tensor_pyramid.hpp"
#include "strokes/curly_planner.hpp"
#include "strokes/impressionist_stroke.hpp"
#include "strokes/stroke.hpp"
#include "track/feature_matches.hpp"

namespace impasto {

// How a frame's strokes came about.
enum class FrameEvent {
    First,     // the first frame: painted from scratch
    Tracked,   // strokes carried over by the feature warp
    Lost,      // too few feature matches: strokes stayed where they were (Chen 2011 §3.2.3)
    Cut,       // the scene changed: painted from scratch
    Repainted, // coherence off: painted from scratch
    Reinitialised  // tracking works again, but not with the frame the anchors sat on: painted from scratch (§3.2.3)
};
const char* toString(FrameEvent e);

// The stages a frame's time is reported by. Curly: TensorField, Tracking, Warping, Tracing, Painting,
// Readback; impressionist: TensorField, Flow, Triangulation, Orientation, Clipping, Colour, Quads,
// Painting, Readback.
enum class Stage {
    TensorField,
    Tracking,
    Warping,
    Tracing,
    Flow,
    Triangulation,
    Orientation,
    Clipping,
    Colour,
    Quads,
    Painting,
    Readback,
};
// The stage's name in reports: the keys of --timings' "stages_ms" and of the bench figures
// ("tensor_field", "tracking", ...).
const char* stageName(Stage s);
// Stage times keyed by stageName(), as the reports write them.
std::map<std::string, double> stageTimesByName(const std::map<Stage, double>& stagesMs);

struct FrameResult {
    int index = 0;
    FrameEvent event = FrameEvent::First;
    int matches = 0;  // feature matches with the previous frame
    FeatureMatches featureMatches;                 // for the debug views (Chen 2011 Fig. 6)
    std::vector<glm::vec2> anchorsBefore, anchorsAfter;  // stroke anchors before and after warping
    // Every point the warp moved (each stroke's anchor and control points), as warpAnchors took them:
    // its mesh's box depends on them (the warp_mesh debug view).
    std::vector<glm::vec2> warpedPoints;
    cv::Mat painting;  // CV_8UC4 RGBA; a wide painter's CV_32FC4 RGBA in 0..1 (FrameDepth)
    std::vector<Stroke> strokes;                      // curly
    // Impressionist, in display order; null for curly. Shared with the painter, which refills the same
    // buffer the next frame unless a caller still holds this one: a fresh copy of every stroke each
    // frame costs page faults on every frame (bench/README.md has the figure).
    std::shared_ptr<const std::vector<ImpressionistStroke>> impressionist;
    TensorPyramid field;
    std::vector<DetailMap> detail;
    PlanStats plan;
    std::vector<uint32_t> quadsPerLayer;
    uint64_t fragments = 0;  // fragment shader invocations of the painting (0 where the device cannot count)
    std::map<Stage, double> stagesMs;        // every stage of the style, 0 where it did nothing
    std::map<std::string, double> passesMs;  // every timed GPU pass by its debug-label name
    double totalMs = 0;

    // The strokes painted, of either style.
    size_t strokeCount() const { return impressionist ? impressionist->size() : strokes.size(); }
};

}  // namespace impasto
