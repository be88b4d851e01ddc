// A plain CPU version of the tensor field maths (Chen 2011 §3.1), written separately from the
// shaders so the tests can compare the GPU passes against it.
#pragma once

#include <vector>

#include <glm/vec4.hpp>
#include <opencv2/core/mat.hpp>

#include "base/params.hpp"
#include "field/tensor_pyramid.hpp"

namespace impasto::reference {

struct ReferenceField {
    TensorPyramid pyramid;               // after pull-push: every level dense
    std::vector<glm::vec4> pixelTensor;  // a, b, P, assigned
    std::vector<DetailMap> detail;
};

ReferenceField computeTensorField(const cv::Mat& rgb8, const FieldParams& params, const std::vector<int>& layerCellPx);

}  // namespace impasto::reference
