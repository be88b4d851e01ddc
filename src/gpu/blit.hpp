// Writing into a host engine's image: a blit scales to its extent and converts to its format.
#pragma once

#include <vulkan/vulkan.h>

#include "gpu/context.hpp"
#include "impasto/image_ref.hpp"

namespace impasto::gpu {

// Blits `source` (Impasto's, in TRANSFER_SRC_OPTIMAL, its writes already made visible to blits) over
// the whole of `output`, whose old contents are discarded, and leaves output in finalLayout with its
// writes available to every later command.
void blitToHostImage(const Context& ctx, VkCommandBuffer cmd, VkImage source, VkExtent2D sourceExtent,
                     const ImageRef& output, VkImageLayout finalLayout);

}  // namespace impasto::gpu
