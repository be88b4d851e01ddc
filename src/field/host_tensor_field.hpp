// The tensor field of GpuTensorField computed by the CPU itself: the same passes (luminance, blur,
// Sobel tensor with its threshold and hysteresis, region sums, pyramid base, fill, pull, push) in the
// same order and arithmetic, for a CPU Vulkan driver, whose compute shaders run on the same cores
// slower than this compiled code. Its pyramid, magnitude and the layers' detail maps equal the GPU's
// to float rounding (tests/field_host_tensor_test.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include <glm/vec4.hpp>
#include <opencv2/core/mat.hpp>

#include "base/params.hpp"
#include "field/gpu_tensor_field.hpp"
#include "field/tensor_pyramid.hpp"

namespace impasto {

// The frame's luminance as the passes see it (luminance.comp's Rec. 601 weights, in [0, 1]), CV_32F,
// from a CV_8UC3 RGB frame.
cv::Mat fieldLuminance(const cv::Mat& rgb8);

// The Gaussian the blur passes apply (gaussian_blur.comp): exp(-i^2 / (2 sigma^2)) for |i| <= radius,
// normalised, borders clamped to the nearest pixel, along x and then y.
int32_t blurRadius(float sigma);
cv::Mat blurLuminance(const cv::Mat& luminance, float sigma);

// The fill's weights exp(-d / fillSigma) by squared distance d^2 = dx^2 + dy^2 in 0..8 (pyramid_fill.comp).
std::array<float, 9> fillWeights(float fillSigma);

// The pyramid from its entries (a, b, assigned, source) level after level as the passes lay them out.
TensorPyramid pyramidFromEntries(const float* entries, const std::vector<PyramidLevelLayout>& levels,
                                 uint32_t width, uint32_t height, int regionPx);

class HostTensorField {
public:
    // layerCellPx: region side of every painting layer, for the detail maps (none: no maps).
    HostTensorField(uint32_t width, uint32_t height, const FieldParams& params, FieldOutputs outputs,
                    std::vector<uint32_t> layerCellPx = {});

    // The field of a frame from its fieldLuminance; the outputs are read until the next call.
    void compute(const cv::Mat& luminance);
    void setEdgeThreshold(float threshold) { params_.edgeThreshold = threshold; }
    void forgetVerdicts() { forgetVerdicts_ = true; }

    TensorPyramid pyramid() const;
    std::vector<DetailMap> detailMaps() const;
    const cv::Mat& magnitude() const { return magnitude_; }

private:
    uint32_t width_, height_;
    FieldParams params_;
    std::vector<PyramidLevelLayout> levels_;
    bool readPyramid_, readMagnitude_;
    bool forgetVerdicts_ = true;
    std::vector<uint8_t> verdict_;          // per pixel: 0 none yet, 1 weak, 2 strong (sobel_tensor.comp)
    std::vector<glm::vec4> sums_, raw_, filled_;  // region sums; the pyramid pulled and filled
    std::vector<uint32_t> cells_;                  // each layer's region side
    std::vector<std::vector<float>> layerSums_;    // each layer's regions' sums of P
    std::vector<std::pair<size_t, int>> regionRows_;  // (layer, region row): the sums' tasks
    cv::Mat magnitude_;                            // P per pixel, read or summed for the layers
};

}  // namespace impasto
