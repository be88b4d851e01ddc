// Clipping strokes to the edges of the image (Litwinowicz 1997 §3.A steps 1-4 and Appendix A).
//
// This is the CPU reference of the edge image; the GPU path computes the same blur + Sobel magnitude
// and hands it to clipStrokes().
#pragma once

#include <span>

#include <opencv2/core/mat.hpp>

#include "base/params.hpp"
#include "strokes/impressionist_stroke.hpp"

namespace impasto {

// §3.A step 1: (30 r + 59 g + 11 b) / 100 on the 0..255 scale, CV_32F. rgb8: CV_8UC3 RGB or CV_8UC4 RGBA.
cv::Mat impressionistIntensity(const cv::Mat& rgb8);

// §3.A steps 2-3: Sobel magnitude of the intensity blurred by a Gaussian of `sigma` px (0 = no blur).
// The Sobel is OpenCV's unnormalised 3x3 (8 x the per-pixel slope, as in [Jain95]); only the ups and
// downs of the magnitude matter to clipping, so its scale is free. CV_32F.
cv::Mat clippingMagnitude(const cv::Mat& intensity, float sigma);

// Appendix A: grows the stroke from its centre in unit steps along +-(cos angle, sin angle) until half
// its length is reached or the bilinearly sampled magnitude decreases; sets end1 (+ side) and end2.
// Two readings of the appendix are fixed here: the half-length test measures from the centre (the
// text compares the last two points, which are always one step apart), and the way back is
// (-dirx, -diry) (the text's (-dirx, diry) is a typo). Unit steps would cut every length down to an
// even number, so a last, shorter step reaches exactly half the length when nothing stops it first.
// With params.clip false the ends are the unclipped ends at +-length/2 (Color Plate 2).
// params.clipAtPeaksOnly: a decrease stops the stroke only after the magnitude has risen on the way,
// so a stroke next to an edge still grows away from it (the Canny-like "local maximum" reading).
// `following` (follow in px; 0 = the paper): each half's reach is a running value that blends in a new
// clipped reach within `follow` of it, so noise that moves the stopping step does not make ends flicker.
void clipStroke(ImpressionistStroke& stroke, const cv::Mat& magnitude, const ImpressionistParams& params,
                Following following = {});
void clipStrokes(std::span<ImpressionistStroke> strokes, const cv::Mat& magnitude,
                 const ImpressionistParams& params, Following following = {});

}  // namespace impasto
