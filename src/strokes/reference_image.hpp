// The image a layer's strokes take their colours from, and how two colours are compared.
#pragma once

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <opencv2/core/mat.hpp>

#include "impasto/params.hpp"

namespace impasto {

// CV_8UC3 RGB from a CV_8UC3 RGB (or CV_8UC4 RGBA) frame, blurred with `sigma` px (Hertzmann 1998:
// each layer paints a blurred reference; sigma <= 0: no blur). The blur runs on 8-bit data, where
// OpenCV's Gaussian is bit-exact on every platform and already rounds to whole levels, so a float
// copy would sample the same values at four times the memory (and cost a conversion per frame).
// From kHalfResolutionSigma on, the image has no detail at the pixel scale left: it is blurred at
// half resolution and resampled, a quarter of the cost at sigma 5 (the coarse layer), and within 2
// levels of the full-resolution blur at sigma 5 and 4 at sigma 2.5, 0.2-0.25 on average (four
// frames of vtest and fruits at 1024x768).
inline constexpr float kHalfResolutionSigma = 2.5f;
cv::Mat makeReference(const cv::Mat& rgb8, float sigma);

// The same, into buffers kept from one call to the next (a video's layers), so that each frame does
// not allocate and fault in its images again; returns `buffers.out`. A buffer some other Mat still
// shares is let go first, never written.
struct ReferenceBuffers {
    cv::Mat rgb, half, halfBlurred, out;
};
cv::Mat makeReference(const cv::Mat& rgb8, float sigma, ReferenceBuffers& buffers);

// Bilinear colour at px (origin at the top-left corner of pixel 0,0; pixel centres at i + 0.5),
// clamped to the border, as RGB floats in 0..255. `reference` is CV_8UC3 RGB (makeReference) or
// CV_32FC3 RGB in 0..255; both give the same result for the same values. Throws impasto::Error for
// any other type.
glm::vec3 sampleReference(const cv::Mat& reference, glm::vec2 px);

// Colour difference on the 0..255 scale of LayerParams::colourThreshold (Chen 2011 §3.3 allows RGB
// or HSV). RGB: Euclidean distance. HSV: Euclidean distance inside the HSV cone (hue as the angle,
// S*V as the radius, V as the height), times 255. The cone keeps hue from mattering where it is
// meaningless (greys, darks), and its scale matches RGB's within a factor of about 1.7
// (black-white: 255 vs 441 in RGB; red-blue: 442 vs 361), so thresholds carry over roughly.
float colourDistance(glm::vec3 a, glm::vec3 b, ColourSpace space);

}  // namespace impasto
