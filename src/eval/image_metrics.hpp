// Image comparisons shared by `impasto eval` and the tests. Inputs are 8-bit RGB (CV_8UC3, RGB order) of
// equal size unless stated; a mismatch throws impasto::Error.
#pragma once

#include <cstddef>

#include <opencv2/core/mat.hpp>

namespace impasto {

// Fidelity: both images blurred with a Gaussian of sigma pixels (so brush texture does not count, only the
// colours it lays down), converted from sRGB to CIE Lab, then the mean CIE76 ΔE (Euclidean Lab distance).
// About 2.3 is a just noticeable difference.
double meanDeltaE76AfterBlur(const cv::Mat& aRgb8, const cv::Mat& bRgb8, double sigma = 4.0);

// Pixels whose every channel is within tolerance of colour (e.g. the magenta canvas left unpainted).
size_t countColourPixels(const cv::Mat& rgb8, cv::Vec3b colour, int tolerance);

// The same input painted twice with the same seed on two different canvas colours: where the two differ by
// more than tolerance in any channel, the canvas shows through the strokes.
size_t countCanvasShowThrough(const cv::Mat& paintedOnCanvasA, const cv::Mat& paintedOnCanvasB, int tolerance);

// Mean |a - b| over all pixels and channels, on the 0-255 scale; any 8-bit channel count.
double meanAbsoluteDifference(const cv::Mat& a, const cv::Mat& b);

}  // namespace impasto
