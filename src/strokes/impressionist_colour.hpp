// Stroke colours (Litwinowicz 1997 §3.A "Stroke Generation", "Random Perturbations", step 5).
#pragma once

#include <span>

#include <glm/vec3.hpp>
#include <opencv2/core/mat.hpp>

#include "strokes/impressionist_stroke.hpp"

namespace impasto {

// CV_32FC3 RGB on 0..255 of an 8-bit RGB or RGBA frame, ready for bilinear sampling.
cv::Mat impressionistColourSource(const cv::Mat& rgb8);

// The input's bilinear colour at the centre, plus dColour, times dIntensity, clamped to [0, ceiling],
// then scaled to 0..1 (the paper clamps after both perturbations, at white; a frame of more than 8 bits
// may keep its highlights above it).
glm::vec3 strokeColour(const ImpressionistStroke& stroke, const cv::Mat& colourSource, float ceiling = 255.f);

// Colours every stroke from colourSource (impressionistColourSource's, or the CV_8UC3 RGB frame itself,
// read as floats at the four pixels each stroke samples: the same colours), its running colour following the video as `following` says
// (impressionist_stroke.hpp; the change is measured per channel on 0..255). follow = 0 re-samples every
// frame as the paper does.
void colourStrokes(std::span<ImpressionistStroke> strokes, const cv::Mat& colourSource,
                   Following following = {}, float ceiling = 255.f);

}  // namespace impasto
