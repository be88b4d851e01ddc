// Dense Inverse Search optical flow (Kroeger, Timofte, Dai, Van Gool 2016, "Fast Optical Flow using Dense
// Inverse Search"): coarse to fine over an image pyramid, at each level a grid of overlapping patches is
// matched by inverse-compositional Lucas-Kanade on mean-normalised patches (with OpenCV's addition of
// spatial propagation: each patch also tries its neighbours' flow), the patch flows are densified by
// weighting each with its photometric error at the pixel, and a variational refinement (colour and
// gradient constancy, smoothness; robust penalties, SOR) smooths the dense flow. The presets mirror
// OpenCV's DISOpticalFlow presets, whose role this has in the core.
#pragma once

#include <opencv2/core/mat.hpp>

namespace impasto {

struct DisParams {
    int finestScale = 2;       // the finest pyramid level computed (0 = full size); bilinear upscaling above it
    int patchSize = 8;         // patch side in pixels
    int patchStride = 4;       // grid spacing of the patches
    int descentIterations = 16;  // inverse-search steps per patch, shared between the two propagation passes
    int refineIterations = 5;  // fixed-point iterations of the variational refinement per level; 0 = none
    float alpha = 20.f;        // smoothness weight
    float gamma = 10.f;        // gradient constancy weight
    float delta = 5.f;         // colour constancy weight
    bool spatialPropagation = true;
};

// OpenCV's presets: ULTRAFAST (no propagation, no refinement), FAST, MEDIUM (finer and larger patches).
DisParams disUltrafast();
DisParams disFast();
DisParams disMedium();

// CV_32FC2 flow from prev to cur (both CV_8UC1 of one size): the content at p in prev is at p + flow(p).
cv::Mat disFlow(const cv::Mat& prevGrey, const cv::Mat& curGrey, const DisParams& params);

}  // namespace impasto
