// One image a host owns, as Impasto's calls take it (installed as <impasto/image_ref.hpp>). A leaf:
// the Vulkan headers only, so the library's own layers that move host images include it too.
#pragma once

#include <vulkan/vulkan.h>

namespace impasto {

// One image the host owns, in the state it is in now.
struct ImageRef {
    VkImage image;
    VkImageView view;              // may be VK_NULL_HANDLE: Impasto reads and writes the image with blits
    VkFormat format;
    VkExtent2D extent;
    VkImageLayout layout;          // its current layout
    VkPipelineStageFlags2 stage;   // the stages of its last use (what Impasto's first barrier waits for)
    VkAccessFlags2 access;         // the accesses of its last use
};

}  // namespace impasto
