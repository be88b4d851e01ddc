// Chen 2011 §3.1 on the GPU: records the compute passes that turn a frame into the tensor field
// pyramid and the per-layer region sums, and reads back what the CPU stroke tracer needs.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <vulkan/vulkan.h>

#include "base/params.hpp"
#include "field/tensor_pyramid.hpp"
#include "gpu/compute_pipeline.hpp"
#include "gpu/context.hpp"
#include "gpu/resources.hpp"
#include "gpu/timestamps.hpp"

namespace impasto {

struct PyramidLevelLayout {
    uint32_t offset, width, height;  // entries, in the one buffer that holds all levels
};

// Level sizes for an image: regions of regionPx at the base, halved (rounding up) to 1x1.
std::vector<PyramidLevelLayout> pyramidLayout(uint32_t width, uint32_t height, uint32_t regionPx);

// What a tensor field reads back: the pyramid with the layers' detail maps, the per-pixel gradient
// magnitude P (the impressionist style clips strokes at its edges), or both. Without the pyramid,
// its passes are not recorded at all.
enum class FieldOutputs { Pyramid, PyramidAndMagnitude, Magnitude };

class GpuTensorField {
public:
    // frame: the packed RGBA8 frame (width x height) the passes read, filled before each record.
    // layerCellPx: region side of every painting layer, for the detail classes.
    // slots: frames in flight, each with its own readback buffers.
    GpuTensorField(const gpu::Context& ctx, const gpu::Buffer& frame, uint32_t width, uint32_t height,
                   const FieldParams& params, std::vector<uint32_t> layerCellPx,
                   FieldOutputs outputs = FieldOutputs::Pyramid, uint32_t slots = 1);

    // Records every pass the outputs need, from the frame buffer to the slot's readback buffers.
    void record(VkCommandBuffer cmd, gpu::GpuTimer& timer, uint32_t slot = 0);
    // The Sobel magnitude below which a pixel holds no tensor, from the next record on (until set:
    // FieldParams::edgeThreshold).
    void setEdgeThreshold(float threshold) { params_.edgeThreshold = threshold; }
    // The next record starts without the verdicts of earlier frames (FieldParams::edgeHysteresis).
    void forgetVerdicts() { forgetVerdicts_ = true; }
    // After the fence of the submission that recorded the slot; each needs its output.
    TensorPyramid pyramid(uint32_t slot = 0) const;
    std::vector<DetailMap> detailMaps(uint32_t slot = 0) const;
    // The Sobel magnitude P of every pixel (CV_32F, luminance in [0, 1]).
    cv::Mat magnitude(uint32_t slot = 0) const;

    uint32_t width() const { return width_; }
    uint32_t height() const { return height_; }
    const std::vector<PyramidLevelLayout>& levels() const { return levels_; }

private:
    // The region sums and the pull-push passes, from the Sobel pass's tensors to the filled pyramid.
    void recordPyramid(VkCommandBuffer cmd, gpu::GpuTimer& timer);

    struct LayerRegions {
        uint32_t cellPx, regionsX, regionsY, offset;
    };
    struct Readback {
        gpu::Buffer pyramid, layers, magnitude;
    };

    const gpu::Context& ctx_;
    uint32_t width_, height_;
    FieldParams params_;
    std::vector<PyramidLevelLayout> levels_;
    std::vector<LayerRegions> layers_;
    uint32_t pyramidEntries_ = 0, layerEntries_ = 0;

    gpu::Buffer luma_, pixelTensor_, magnitude_, blockTensor_, baseSums_, layerSums_, raw_, filled_, blurTemp_,
        verdict_;
    std::vector<Readback> readbacks_;
    bool readPyramid_, readMagnitude_;
    bool blockSums_ = false;      // regions summed from 2 x 2 block sums (every region side even)
    bool writePixels_ = true;     // the per-pixel tensors are kept, for region_sum to sum directly
    bool baseFromSobel_ = false;  // the pyramid base's 4 x 4 region sums come from the Sobel pass
    bool forgetVerdicts_ = true;  // verdict_ is cleared before the next Sobel pass
    size_t topLevel_ = 0;         // the lowest pyramid level pyramid_top.comp does (with all above)
    gpu::ComputePipeline luminance_, blur_, sobel_, regionSum_, base_, fill_, pull_, push_, top_;
    gpu::DescriptorPool pool_;
    VkDescriptorSet luminanceSet_, blurHSet_, blurVSet_, sobelSet_, baseSumSet_, layerSumSet_, baseSet_, fillSet_,
        pullSet_, pushSet_, topSet_;
};

}  // namespace impasto
