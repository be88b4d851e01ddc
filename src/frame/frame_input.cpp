#include "frame/frame_input.hpp"

#include <cstring>

#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "gpu/barriers.hpp"
#include "gpu/blit.hpp"

namespace impasto {
namespace {

constexpr VkPipelineStageFlags2 kTransfers = VK_PIPELINE_STAGE_2_COPY_BIT | VK_PIPELINE_STAGE_2_BLIT_BIT;

}  // namespace

FrameInput::FrameInput(const gpu::Context& ctx, uint32_t width, uint32_t height, uint32_t slots)
    : ctx_(ctx), width_(width), height_(height) {
    const VkDeviceSize bytes = VkDeviceSize(width) * height * 4;
    buffer_ = gpu::Buffer(ctx, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                          gpu::MemoryUse::Device, "frame");
    image_ = gpu::Image(ctx, width, height, 1, VK_FORMAT_R8G8B8A8_UNORM,
                        VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                        "frame image");
    if (ctx.ownsDevice()) {
        upload_ = gpu::Buffer(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, gpu::MemoryUse::Upload, "frame upload");
    } else {
        for (uint32_t s = 0; s < slots; ++s)
            readbacks_.emplace_back(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, gpu::MemoryUse::Readback,
                                    "frame readback");
    }
}

void FrameInput::upload(const cv::Mat& rgb8) {
    if (rgb8.type() != CV_8UC3 || uint32_t(rgb8.cols) != width_ || uint32_t(rgb8.rows) != height_)
        throw Error("internal error: the painter expects a " + std::to_string(width_) + "x" +
                    std::to_string(height_) + " RGB8 frame");
    if (!upload_) throw Error("internal error: a host engine's frame comes as an image, not uploaded");
    uploaded_ = rgb8;
    cv::Mat rgba(int(height_), int(width_), CV_8UC4, upload_.mapped());
    cv::cvtColor(rgb8, rgba, cv::COLOR_RGB2RGBA);
}

void FrameInput::recordImageForWriting(VkCommandBuffer cmd) {
    using namespace gpu;
    // The previous frame's stroke pass samples the image; the first use has nothing to keep.
    pipelineBarrier(ctx_, cmd, {},
                    {imageBarrier(image_.handle(), VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, VK_ACCESS_2_NONE,
                                  imageWritten_ ? VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL : VK_IMAGE_LAYOUT_UNDEFINED,
                                  kTransfers, VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL)});
    imageWritten_ = true;
}

void FrameInput::recordUpload(VkCommandBuffer cmd, gpu::GpuTimer& timer) {
    using namespace gpu;
    TimedPass t(ctx_, timer, cmd, "upload");
    // The previous frame's compute passes read the buffer before this frame overwrites it.
    pipelineBarrier(ctx_, cmd,
                    {memoryBarrier(VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_COPY_BIT,
                                   VK_ACCESS_2_TRANSFER_WRITE_BIT)});
    recordImageForWriting(cmd);
    VkBufferCopy copy{0, 0, upload_.size()};
    ctx_.vk().CmdCopyBuffer(cmd, upload_.handle(), buffer_.handle(), 1, &copy);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {width_, height_, 1};
    ctx_.vk().CmdCopyBufferToImage(cmd, upload_.handle(), image_.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    pipelineBarrier(ctx_, cmd,
                    {memoryBarrier(VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                   VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_READ_BIT)},
                    {imageBarrier(image_.handle(), VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                  VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT,
                                  VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)});
}

void FrameInput::recordFromImage(VkCommandBuffer cmd, gpu::GpuTimer& timer, const ImageRef& input, uint32_t slot) {
    using namespace gpu;
    TimedPass t(ctx_, timer, cmd, "upload");
    pipelineBarrier(ctx_, cmd, {},
                    {imageBarrier(input.image, input.stage, input.access, input.layout, VK_PIPELINE_STAGE_2_BLIT_BIT,
                                  VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)});
    recordImageForWriting(cmd);
    VkImageBlit blit{};
    blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.srcOffsets[1] = {int32_t(input.extent.width), int32_t(input.extent.height), 1};
    blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.dstOffsets[1] = {int32_t(width_), int32_t(height_), 1};
    const bool sameSize = input.extent.width == width_ && input.extent.height == height_;
    ctx_.vk().CmdBlitImage(cmd, input.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, image_.handle(),
                   VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &blit, sameSize ? VK_FILTER_NEAREST : VK_FILTER_LINEAR);
    // The host's image goes back to its layout, its blit read made safe for whatever comes next.
    pipelineBarrier(ctx_, cmd, {},
                    {imageBarrier(input.image, VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_NONE,
                                  VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
                                  VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT, input.layout)});
    recordImageToBuffers(cmd, &readbacks_.at(slot));
}

void FrameInput::recordImageToBuffers(VkCommandBuffer cmd, const gpu::Buffer* readback) {
    using namespace gpu;
    // The previous frame's compute passes read the frame buffer before this copy overwrites it.
    pipelineBarrier(ctx_, cmd,
                    {memoryBarrier(VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_NONE, VK_PIPELINE_STAGE_2_COPY_BIT,
                                   VK_ACCESS_2_TRANSFER_WRITE_BIT)},
                    {imageBarrier(image_.handle(), VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                  VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_COPY_BIT,
                                  VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)});
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {width_, height_, 1};
    ctx_.vk().CmdCopyImageToBuffer(cmd, image_.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buffer_.handle(), 1, &region);
    if (readback)
        ctx_.vk().CmdCopyImageToBuffer(cmd, image_.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback->handle(), 1,
                               &region);
    pipelineBarrier(ctx_, cmd,
                    {memoryBarrier(VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                   VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_2_HOST_BIT,
                                   VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_HOST_READ_BIT)},
                    {imageBarrier(image_.handle(), VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_NONE,
                                  VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT,
                                  VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)});
}

void FrameInput::recordBlitTo(VkCommandBuffer cmd, gpu::GpuTimer& timer, const ImageRef& output,
                              VkImageLayout finalLayout) {
    using namespace gpu;
    TimedPass t(ctx_, timer, cmd, "output");
    pipelineBarrier(ctx_, cmd, {},
                    {imageBarrier(image_.handle(), VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT, VK_ACCESS_2_NONE,
                                  VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_PIPELINE_STAGE_2_BLIT_BIT,
                                  VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)});
    blitToHostImage(ctx_, cmd, image_.handle(), {width_, height_}, output, finalLayout);
    pipelineBarrier(ctx_, cmd, {},
                    {imageBarrier(image_.handle(), VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_NONE,
                                  VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_PIPELINE_STAGE_2_VERTEX_SHADER_BIT,
                                  VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)});
}

cv::Mat FrameInput::pixels(uint32_t slot) const {
    if (upload_) return uploaded_;
    cv::Mat rgba(int(height_), int(width_), CV_8UC4, readbacks_.at(slot).mapped()), rgb;
    cv::cvtColor(rgba, rgb, cv::COLOR_RGBA2RGB);
    return rgb;
}

}  // namespace impasto
