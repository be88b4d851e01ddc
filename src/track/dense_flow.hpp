// Dense optical flow between consecutive frames (Litwinowicz 1997 §3.C uses [Bergen90]; OpenCV's DIS is
// the same family, a coarse-to-fine gradient method, and is fast enough per frame; Farneback is the
// slower alternative).
#pragma once

#include <opencv2/core/mat.hpp>

#include "impasto/params.hpp"

namespace impasto {

// CV_8U grey of an 8-bit RGB or RGBA frame (the flow's input).
cv::Mat flowGrey(const cv::Mat& rgb8);

// CV_32FC2 displacement from prevGrey to curGrey in pixels: the content at p in prev is at
// p + flow(p) in cur. Both CV_8U and of one size.
cv::Mat denseFlow(const cv::Mat& prevGrey, const cv::Mat& curGrey, FlowMethod method = FlowMethod::DisFast);

}  // namespace impasto
