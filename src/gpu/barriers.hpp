// Small value-returning barrier helpers (synchronization2), in the manner of niagara's imageBarrier().
#pragma once

#include <initializer_list>

#include <vulkan/vulkan.h>

#include "gpu/context.hpp"

namespace impasto::gpu {

inline VkMemoryBarrier2 memoryBarrier(VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                                      VkPipelineStageFlags2 dstStage, VkAccessFlags2 dstAccess) {
    VkMemoryBarrier2 b{VK_STRUCTURE_TYPE_MEMORY_BARRIER_2};
    b.srcStageMask = srcStage;
    b.srcAccessMask = srcAccess;
    b.dstStageMask = dstStage;
    b.dstAccessMask = dstAccess;
    return b;
}

inline VkImageMemoryBarrier2 imageBarrier(VkImage image, VkPipelineStageFlags2 srcStage, VkAccessFlags2 srcAccess,
                                          VkImageLayout oldLayout, VkPipelineStageFlags2 dstStage,
                                          VkAccessFlags2 dstAccess, VkImageLayout newLayout, uint32_t layers = 1,
                                          VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT) {
    VkImageMemoryBarrier2 b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER_2};
    b.srcStageMask = srcStage;
    b.srcAccessMask = srcAccess;
    b.dstStageMask = dstStage;
    b.dstAccessMask = dstAccess;
    b.oldLayout = oldLayout;
    b.newLayout = newLayout;
    b.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
    b.image = image;
    b.subresourceRange = {aspect, 0, 1, 0, layers};
    return b;
}

inline void pipelineBarrier(const Context& ctx, VkCommandBuffer cmd, std::initializer_list<VkMemoryBarrier2> memory,
                            std::initializer_list<VkImageMemoryBarrier2> images = {}) {
    VkDependencyInfo dep{VK_STRUCTURE_TYPE_DEPENDENCY_INFO};
    dep.memoryBarrierCount = uint32_t(memory.size());
    dep.pMemoryBarriers = memory.begin();
    dep.imageMemoryBarrierCount = uint32_t(images.size());
    dep.pImageMemoryBarriers = images.begin();
    ctx.fn().cmdPipelineBarrier2(cmd, &dep);
}

// The barrier between two compute passes where the second reads what the first wrote.
inline void computeToCompute(const Context& ctx, VkCommandBuffer cmd) {
    pipelineBarrier(ctx, cmd,
                    {memoryBarrier(VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT,
                                   VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT,
                                   VK_ACCESS_2_SHADER_STORAGE_READ_BIT | VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT)});
}

}  // namespace impasto::gpu
