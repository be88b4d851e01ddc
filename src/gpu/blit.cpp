#include "gpu/blit.hpp"

#include "gpu/barriers.hpp"

namespace impasto::gpu {

void blitToHostImage(const Context& ctx, VkCommandBuffer cmd, VkImage source, VkExtent2D sourceExtent,
                     const ImageRef& output, VkImageLayout finalLayout) {
    pipelineBarrier(ctx, cmd, {},
                    {imageBarrier(output.image, output.stage, output.access, VK_IMAGE_LAYOUT_UNDEFINED,
                                  VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                  VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL)});
    VkImageBlit blit{};
    blit.srcSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.srcOffsets[1] = {int32_t(sourceExtent.width), int32_t(sourceExtent.height), 1};
    blit.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    blit.dstOffsets[1] = {int32_t(output.extent.width), int32_t(output.extent.height), 1};
    const bool sameSize = output.extent.width == sourceExtent.width && output.extent.height == sourceExtent.height;
    ctx.vk().CmdBlitImage(cmd, source, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, output.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                   1, &blit, sameSize ? VK_FILTER_NEAREST : VK_FILTER_LINEAR);
    pipelineBarrier(ctx, cmd, {},
                    {imageBarrier(output.image, VK_PIPELINE_STAGE_2_BLIT_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                  VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT,
                                  VK_ACCESS_2_MEMORY_READ_BIT | VK_ACCESS_2_MEMORY_WRITE_BIT, finalLayout)});
}

}  // namespace impasto::gpu
