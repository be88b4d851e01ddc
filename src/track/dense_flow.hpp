// Dense optical flow between consecutive frames (Litwinowicz 1997 §3.C uses [Bergen90]; DIS, dis_flow.hpp,
// is the same family, a coarse-to-fine gradient method, and is fast enough per frame; Farneback's
// polynomial expansion, farneback_flow.hpp, is the slower alternative).
#pragma once

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "base/params.hpp"

namespace impasto {

// CV_8U grey of an 8-bit RGB or RGBA frame (the flow's input).
cv::Mat flowGrey(const cv::Mat& rgb8);

// CV_32FC2 displacement from prevGrey to curGrey in pixels: the content at p in prev is at
// p + flow(p) in cur. Both CV_8U and of one size.
cv::Mat denseFlow(const cv::Mat& prevGrey, const cv::Mat& curGrey, FlowMethod method = FlowMethod::DisFast);

// The noise of a grey frame, as a standard deviation on the 0..255 scale (after Immerkaer 1996: the
// response to a mask that cancels smooth content, here its median, which edges and texture barely move).
// `response` holds that response (CV_16S), kept by a caller that measures every frame.
double noiseSigma(const cv::Mat& grey8, cv::Mat& response);

// What a frame's texture lets a flow from it measure: the structure tensor of its Sobel derivatives over
// a 9x9 window (about DIS's patch, 8 px, and its overlap). Its images are kept by a caller that measures
// every frame, so they are not allocated (and faulted in) again each time. It needs the frame alone,
// so it can be made beside the flow.
struct FlowTextureBuffers {
    cv::Mat gx, gy;      // CV_16S Sobel derivatives
    cv::Mat xx, yy, xy;  // CV_32F structure tensor over the window
};
void measureFlowTexture(const cv::Mat& grey8, FlowTextureBuffers& texture);

// Keeps of the flow only what the frame it starts from lets be measured (its `texture`, as
// measureFlowTexture makes it), next to that frame's own noise (`noiseSigma`, as noiseSigma measures it);
// the rest follows the shared motion (a 2x3 map of previous -> current points). The aperture problem
// leaves a dense flow free there, and on a noisy flat area it follows the noise: steps of several pixels
// that carry strokes off and open gaps. An eigenvalue of the windowed tensor counts when it is at least
// `textureToNoise` times what the noise alone gives (12 sigma^2 for Sobel derivatives): both, the whole
// flow is kept; only the larger (an edge), its component across the edge; neither (a flat area), none.
// A `textureToNoise` of 0 keeps the whole flow (and needs no texture).
void keepMeasurableFlow(cv::Mat& flow, const FlowTextureBuffers& texture, double noiseSigma,
                        const cv::Matx23f& shared, double textureToNoise);

}  // namespace impasto
