// Pictures of the pipeline's intermediate state, for people: the tensor field (Chen 2011 Fig. 4), stroke
// skeletons (Fig. 9) and the detail classes of a layer. All images are CV_8UC3 in RGB order.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "field/tensor_pyramid.hpp"
#include "strokes/anchor_warp.hpp"
#include "strokes/impressionist_stroke.hpp"
#include "strokes/stroke.hpp"
#include "track/feature_matches.hpp"

namespace impasto {

// The image faded towards white, with a short dark segment along the stroke direction at every point of a
// grid spacingPx apart. The pyramid may have been built at another size; positions are scaled to it.
cv::Mat drawTensorField(const cv::Mat& rgb, const TensorPyramid& pyramid, int level, float spacingPx);

// Every stroke of the given layer (-1 = all layers) as a polyline through its control points on white, each
// in its own colour (picked from its id, so a stroke keeps its colour from frame to frame), with its anchor
// C0 as a dot.
cv::Mat drawStrokeSkeletons(cv::Size size, const std::vector<Stroke>& strokes, int layer);

// The image with each layer region tinted by its class:
//   blue = textureless, yellow = middle-detailed, red = highly detailed.
cv::Mat drawDetailClasses(const cv::Mat& rgb, const DetailMap& detail);

// The previous and the current frame side by side, each feature match a coloured line between its
// two positions (Chen 2011 Fig. 6).
cv::Mat drawFeatureMatches(const cv::Mat& previousRgb, const cv::Mat& currentRgb, const FeatureMatches& m);

// Stroke anchors of the previous frame (red) and where warping moved them (green), joined by a line,
// over the faded current frame.
cv::Mat drawAnchorWarp(const cv::Mat& currentRgb, const std::vector<glm::vec2>& before,
                       const std::vector<glm::vec2>& after);

// The warp's mesh (warpAnchors) where it took its triangles, over the faded current frame: the
// triangles between matches in blue, those reaching the box's ring in grey, slivers (whose anchors
// the nearest-matches rule moved) in orange, and the matches as dots.
cv::Mat drawWarpMesh(const cv::Mat& currentRgb, const std::vector<WarpTriangle>& mesh);

// Litwinowicz 1997 Fig. 1: one in `everyNth` impressionist strokes (picked by a hash of the id) as a line in its colour over the
// faded image, from end to end: clipped (its clipped ends) or not (centre +- length / 2 along its angle).
cv::Mat drawImpressionistStrokes(const cv::Mat& rgb, const std::vector<ImpressionistStroke>& strokes, bool clipped,
                                 int everyNth);

// The orientation field as the strokes sampled it (their running heading, without the stored dTheta): a
// short dark segment at the centre of one in `everyNth` strokes over the faded image.
cv::Mat drawImpressionistHeadings(const cv::Mat& rgb, const std::vector<ImpressionistStroke>& strokes, int everyNth);

// Litwinowicz 1997 Fig. 2: a CV_32F edge magnitude scaled so its 99th percentile is white.
cv::Mat drawEdgeMagnitude(const cv::Mat& magnitude);

// Writes dir/name (".png" added when name has no extension), creating dir if needed.
void writeDebugPng(const std::string& dir, const std::string& name, const cv::Mat& rgb);

}  // namespace impasto
