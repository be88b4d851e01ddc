// Pictures of the pipeline's intermediate state, for people: the tensor field (Chen 2011 Fig. 4), stroke
// skeletons (Fig. 9) and the detail classes of a layer. All images are CV_8UC3 in RGB order.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "field/tensor_pyramid.hpp"
#include "strokes/stroke.hpp"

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

// Writes dir/name (".png" added when name has no extension), creating dir if needed.
void writeDebugPng(const std::string& dir, const std::string& name, const cv::Mat& rgb);

}  // namespace impasto
