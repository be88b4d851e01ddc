#include "field/gpu_tensor_field.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <iterator>
#include <string>

#include "base/error.hpp"
#include "field/host_tensor_field.hpp"
#include "gpu/barriers.hpp"

namespace impasto {
namespace {

constexpr VkBufferUsageFlags kStorage =
    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;

uint32_t divUp(uint32_t a, uint32_t b) { return (a + b - 1) / b; }

struct SizePush { uint32_t width, height; };
struct SobelPush {
    uint32_t width, height;
    float threshold;
    uint32_t writePixels, writeBlocks, writeRegions, writeMagnitude;
    float hysteresis;
};
// sobel_tensor.comp's invocation makes four columns of kSobelRun rows (gpu/shader_constants.h).
constexpr uint32_t kSobelColumns = 4;
struct BlurPush { uint32_t width, height; int32_t radius; float sigma; uint32_t vertical; };
struct RegionPush { uint32_t width, height, regionPx, regionsX, regionsY, offset; };
struct BasePush { uint32_t regionsX, regionsY; };
// pyramid_fill.comp's window weights exp(-d / sigma), by squared distance d^2 = dx^2 + dy^2 in 0..8.
struct FillPush { uint32_t offset, w, h; float weightAt[9]; };
struct LevelPairPush { uint32_t childOffset, childW, childH, parentOffset, parentW, parentH; };
struct TopPush { uint32_t offset, w, h, levels; float weightAt[9]; };
// pyramid_top.comp takes the levels from the first of at most this many entries up: its one
// workgroup (an entry per invocation) does them all in less than a dispatch and a barrier per level
// take.
constexpr uint32_t kTopEntries = kLocalSize * kLocalSize;

}  // namespace

std::vector<PyramidLevelLayout> pyramidLayout(uint32_t width, uint32_t height, uint32_t regionPx) {
    // A side of no regions never halves to 1.
    if (width == 0 || height == 0 || regionPx == 0)
        throw Error("tensor field: no pyramid for a " + std::to_string(width) + "x" + std::to_string(height) +
                    " frame in regions of " + std::to_string(regionPx) + " px");
    std::vector<PyramidLevelLayout> levels;
    uint32_t w = divUp(width, regionPx), h = divUp(height, regionPx), offset = 0;
    for (;;) {
        levels.push_back({offset, w, h});
        offset += w * h;
        if (w == 1 && h == 1) break;
        w = divUp(w, 2);
        h = divUp(h, 2);
    }
    return levels;
}

GpuTensorField::GpuTensorField(const gpu::Context& ctx, const gpu::Buffer& frame, uint32_t width, uint32_t height,
                               const FieldParams& params, std::vector<uint32_t> layerCellPx, FieldOutputs outputs,
                               uint32_t slots)
    : ctx_(ctx),
      width_(width),
      height_(height),
      params_(params),
      levels_(pyramidLayout(width, height, uint32_t(std::max(1, params.regionPx)))),
      readPyramid_(outputs != FieldOutputs::Magnitude),
      readMagnitude_(outputs != FieldOutputs::Pyramid),
      luminance_(ctx, "luminance.comp", 2, sizeof(SizePush)),
      blur_(ctx, "gaussian_blur.comp", 2, sizeof(BlurPush)),
      sobel_(ctx, "sobel_tensor.comp", 7, sizeof(SobelPush), {params.blurSigma > 0.f ? 0 : 1}),
      regionSum_(ctx, "region_sum.comp", 2, sizeof(RegionPush)),
      base_(ctx, "pyramid_base.comp", 2, sizeof(BasePush)),
      fill_(ctx, "pyramid_fill.comp", 2, sizeof(FillPush)),
      pull_(ctx, "pyramid_pull.comp", 2, sizeof(LevelPairPush)),
      push_(ctx, "pyramid_push.comp", 1, sizeof(LevelPairPush)),
      top_(ctx, "pyramid_top.comp", 2, sizeof(TopPush)),
      pool_(ctx, 12, 28) {
    for (uint32_t cell : layerCellPx) {
        cell = std::max(1u, cell);
        layers_.push_back({cell, divUp(width, cell), divUp(height, cell), layerEntries_});
        layerEntries_ += layers_.back().regionsX * layers_.back().regionsY;
    }
    pyramidEntries_ = levels_.back().offset + 1;
    // Region sums from the 2 x 2 block sums when every region is whole blocks (the default sides are).
    blockSums_ = readPyramid_ && std::max(1, params.regionPx) % 2 == 0;
    for (const LayerRegions& l : layers_) blockSums_ = blockSums_ && l.cellPx % 2 == 0;
    writePixels_ = readPyramid_ && !blockSums_;
    // The Sobel pass sums 4 x 4 regions as it goes (sobel_tensor.comp), so the default base needs no
    // region_sum pass.
    baseFromSobel_ = readPyramid_ && params.regionPx == 4;
    const VkDeviceSize pixels = VkDeviceSize(width) * height;
    const VkDeviceSize blocks = VkDeviceSize(divUp(width, 2)) * divUp(height, 2);
    const VkDeviceSize vec4 = 16;
    using gpu::MemoryUse;
    const bool luma = params.blurSigma > 0.f;  // else the Sobel pass reads the frame (sobel_tensor.comp)
    luma_ = gpu::Buffer(ctx, luma ? pixels * 4 : 4, kStorage, MemoryUse::Device, "luminance");
    blurTemp_ = gpu::Buffer(ctx, params.blurSigma > 0.f ? pixels * 4 : 4, kStorage, MemoryUse::Device, "blur temp");
    pixelTensor_ = gpu::Buffer(ctx, writePixels_ ? pixels * vec4 : vec4, kStorage, MemoryUse::Device, "pixel tensors");
    magnitude_ = gpu::Buffer(ctx, readMagnitude_ ? pixels * 4 : 4, kStorage, MemoryUse::Device, "magnitude");
    blockTensor_ = gpu::Buffer(ctx, blockSums_ ? blocks * vec4 : vec4, kStorage, MemoryUse::Device, "2x2 block tensors");
    verdict_ = gpu::Buffer(ctx, params.edgeHysteresis > 0.f ? pixels * 4 : 4, kStorage, MemoryUse::Device,
                           "edge verdicts");
    // Without the pyramid its buffers are placeholders of one entry, which the descriptor sets of
    // the passes never recorded still point at.
    const VkDeviceSize baseBytes = readPyramid_ ? VkDeviceSize(levels_[0].width) * levels_[0].height * vec4 : vec4;
    const VkDeviceSize pyramidBytes = readPyramid_ ? pyramidEntries_ * vec4 : vec4;
    const VkDeviceSize layerBytes = readPyramid_ ? std::max<VkDeviceSize>(1, layerEntries_) * vec4 : vec4;
    baseSums_ = gpu::Buffer(ctx, baseBytes, kStorage, MemoryUse::Device, "base region sums");
    layerSums_ = gpu::Buffer(ctx, layerBytes, kStorage, MemoryUse::Device, "layer region sums");
    raw_ = gpu::Buffer(ctx, pyramidBytes, kStorage, MemoryUse::Device, "pyramid (pulled)");
    filled_ = gpu::Buffer(ctx, pyramidBytes, kStorage, MemoryUse::Device, "pyramid (filled)");
    for (uint32_t s = 0; s < std::max(1u, slots); ++s) {
        Readback r;
        if (readPyramid_) {
            r.pyramid = gpu::Buffer(ctx, pyramidBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Readback,
                                    "pyramid readback");
            r.layers = gpu::Buffer(ctx, layerBytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Readback,
                                   "layer sums readback");
        }
        if (readMagnitude_)
            r.magnitude = gpu::Buffer(ctx, pixels * 4, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryUse::Readback,
                                      "magnitude readback");
        readbacks_.push_back(std::move(r));
    }

    auto set = [&](const gpu::ComputePipeline& p, std::initializer_list<const gpu::Buffer*> buffers) {
        VkDescriptorSet s = pool_.allocate(p.setLayout());
        gpu::writeBufferSet(ctx, s, buffers);
        return s;
    };
    luminanceSet_ = set(luminance_, {&frame, &luma_});
    blurHSet_ = set(blur_, {&luma_, &blurTemp_});
    blurVSet_ = set(blur_, {&blurTemp_, &luma_});
    sobelSet_ = set(sobel_, {&luma_, &pixelTensor_, &blockTensor_, &frame, &baseSums_, &magnitude_, &verdict_});
    const gpu::Buffer& summed = blockSums_ ? blockTensor_ : pixelTensor_;
    baseSumSet_ = set(regionSum_, {&summed, &baseSums_});
    layerSumSet_ = set(regionSum_, {&summed, &layerSums_});
    baseSet_ = set(base_, {&baseSums_, &raw_});
    fillSet_ = set(fill_, {&raw_, &filled_});
    pullSet_ = set(pull_, {&filled_, &raw_});
    pushSet_ = set(push_, {&filled_});
    topSet_ = set(top_, {&raw_, &filled_});
    // The lowest level of the top pass: the first whose every level up is small (the last is 1x1).
    topLevel_ = levels_.size() - 1;
    while (topLevel_ > 0 && levels_[topLevel_ - 1].width * levels_[topLevel_ - 1].height <= kTopEntries) --topLevel_;
}

void GpuTensorField::record(VkCommandBuffer cmd, gpu::GpuTimer& timer, uint32_t slot) {
    using namespace gpu;
    const Readback& readback = readbacks_.at(slot);
    // The previous frame's passes (the same scratch buffers, earlier in the queue) finish first.
    computeToCompute(ctx_, cmd);
    if (forgetVerdicts_ && params_.edgeHysteresis > 0.f) {
        pipelineBarrier(ctx_, cmd,
                        {memoryBarrier(VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                       VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                       VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT)});
        ctx_.vk().CmdFillBuffer(cmd, verdict_.handle(), 0, VK_WHOLE_SIZE, 0);
        pipelineBarrier(ctx_, cmd,
                        {memoryBarrier(VK_PIPELINE_STAGE_2_ALL_TRANSFER_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                       VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                       VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT)});
    }
    forgetVerdicts_ = false;
    if (params_.blurSigma > 0.f) {
        {
            TimedPass t(ctx_, timer, cmd, "luminance");
            SizePush p{width_, height_};
            luminance_.dispatch(cmd, luminanceSet_, &p, width_, height_);
            computeToCompute(ctx_, cmd);
        }
        TimedPass t(ctx_, timer, cmd, "gaussian_blur");
        int32_t radius = blurRadius(params_.blurSigma);
        // Each invocation makes kBlurRun outputs along the blur's direction (gaussian_blur.comp).
        BlurPush h{width_, height_, radius, params_.blurSigma, 0};
        blur_.dispatch(cmd, blurHSet_, &h, divUp(width_, kBlurRun), height_);
        computeToCompute(ctx_, cmd);
        BlurPush v{width_, height_, radius, params_.blurSigma, 1};
        blur_.dispatch(cmd, blurVSet_, &v, width_, divUp(height_, kBlurRun));
        computeToCompute(ctx_, cmd);
    }
    {
        TimedPass t(ctx_, timer, cmd, "sobel_tensor");
        SobelPush p{width_,         height_,        params_.edgeThreshold, writePixels_,
                    blockSums_,     baseFromSobel_, readMagnitude_,        params_.edgeHysteresis};
        sobel_.dispatch(cmd, sobelSet_, &p, divUp(width_, kSobelColumns), divUp(height_, kSobelRun));
        computeToCompute(ctx_, cmd);
    }
    if (readPyramid_) recordPyramid(cmd, timer);
    {
        TimedPass t(ctx_, timer, cmd, "readback_field");
        pipelineBarrier(ctx_, cmd,
                        {memoryBarrier(VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                       VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_READ_BIT)});
        if (readPyramid_) {
            VkBufferCopy pyramidCopy{0, 0, readback.pyramid.size()};
            ctx_.vk().CmdCopyBuffer(cmd, filled_.handle(), readback.pyramid.handle(), 1, &pyramidCopy);
            VkBufferCopy layerCopy{0, 0, readback.layers.size()};
            ctx_.vk().CmdCopyBuffer(cmd, layerSums_.handle(), readback.layers.handle(), 1, &layerCopy);
        }
        if (readMagnitude_) {
            VkBufferCopy magnitudeCopy{0, 0, readback.magnitude.size()};
            ctx_.vk().CmdCopyBuffer(cmd, magnitude_.handle(), readback.magnitude.handle(), 1, &magnitudeCopy);
        }
        pipelineBarrier(ctx_, cmd,
                        {memoryBarrier(VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                       VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT)});
    }
}

void GpuTensorField::recordPyramid(VkCommandBuffer cmd, gpu::GpuTimer& timer) {
    using namespace gpu;
    {
        TimedPass t(ctx_, timer, cmd, "region_sum");
        const PyramidLevelLayout& l0 = levels_[0];
        // Over the 2 x 2 blocks, a region of side c is c / 2 blocks; the blocks along the right and
        // bottom sides hold only the pixels there are, so partial regions sum the same pixels.
        const uint32_t scale = blockSums_ ? 2 : 1, w = divUp(width_, scale), h = divUp(height_, scale);
        RegionPush p{w, h, uint32_t(std::max(1, params_.regionPx)) / scale, l0.width, l0.height, 0};
        if (!baseFromSobel_) regionSum_.dispatch(cmd, baseSumSet_, &p, l0.width, l0.height);
        // Every layer's regions share one buffer, each dispatch writing its own range.
        for (const LayerRegions& l : layers_) {
            RegionPush lp{w, h, l.cellPx / scale, l.regionsX, l.regionsY, l.offset};
            regionSum_.dispatch(cmd, layerSumSet_, &lp, l.regionsX, l.regionsY);
        }
        computeToCompute(ctx_, cmd);
        BasePush b{l0.width, l0.height};
        base_.dispatch(cmd, baseSet_, &b, l0.width, l0.height);
        computeToCompute(ctx_, cmd);
    }
    {
        TimedPass t(ctx_, timer, cmd, "pyramid_pull");
        FillPush f{};
        const std::array<float, 9> weights = fillWeights(params_.fillSigma);
        std::copy(weights.begin(), weights.end(), std::begin(f.weightAt));
        for (size_t k = 0; k < topLevel_; ++k) {
            const PyramidLevelLayout& l = levels_[k];
            f.offset = l.offset;
            f.w = l.width;
            f.h = l.height;
            fill_.dispatch(cmd, fillSet_, &f, l.width, divUp(l.height, kFillRun));
            computeToCompute(ctx_, cmd);
            const PyramidLevelLayout& up = levels_[k + 1];
            LevelPairPush p{l.offset, l.width, l.height, up.offset, up.width, up.height};
            pull_.dispatch(cmd, pullSet_, &p, up.width, up.height);
            computeToCompute(ctx_, cmd);
        }
        // The top levels, pushed back down to the lowest of them too.
        const PyramidLevelLayout& top = levels_[topLevel_];
        TopPush tp{top.offset, top.width, top.height, uint32_t(levels_.size() - topLevel_), {}};
        std::copy(std::begin(f.weightAt), std::end(f.weightAt), std::begin(tp.weightAt));
        top_.dispatch(cmd, topSet_, &tp, kLocalSize, kLocalSize);  // one workgroup
        computeToCompute(ctx_, cmd);
    }
    {
        TimedPass t(ctx_, timer, cmd, "pyramid_push");
        for (size_t k = topLevel_; k-- > 0;) {
            const PyramidLevelLayout& l = levels_[k];
            const PyramidLevelLayout& up = levels_[k + 1];
            LevelPairPush p{l.offset, l.width, l.height, up.offset, up.width, up.height};
            push_.dispatch(cmd, pushSet_, &p, l.width, l.height);
            computeToCompute(ctx_, cmd);
        }
    }
}

TensorPyramid GpuTensorField::pyramid(uint32_t slot) const {
    if (!readPyramid_) throw Error("internal error: the tensor field was made without pyramid readback");
    return pyramidFromEntries(readbacks_.at(slot).pyramid.as<float>(), levels_, width_, height_, params_.regionPx);
}

cv::Mat GpuTensorField::magnitude(uint32_t slot) const {
    if (!readMagnitude_) throw Error("internal error: the tensor field was made without magnitude readback");
    // A copy: the readback buffer is the next frame's in this slot.
    return cv::Mat(int(height_), int(width_), CV_32F, const_cast<float*>(readbacks_.at(slot).magnitude.as<float>()))
        .clone();
}

std::vector<DetailMap> GpuTensorField::detailMaps(uint32_t slot) const {
    if (!readPyramid_) throw Error("internal error: the tensor field was made without pyramid readback");
    std::vector<DetailMap> maps;
    // Each region's sum is a vec4 of which z sums P.
    const float* data = readbacks_.at(slot).layers.as<float>();
    for (const LayerRegions& l : layers_)
        maps.push_back(detailMapFromSums(data + 4 * size_t(l.offset) + 2, 4, width_, height_, l.cellPx, params_));
    return maps;
}

}  // namespace impasto
