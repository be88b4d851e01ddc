#include "gpu/check.hpp"

namespace impasto::gpu {

const char* resultName(VkResult r) {
    switch (r) {
#define IMPASTO_CASE(x) case x: return #x;
        IMPASTO_CASE(VK_SUCCESS)
        IMPASTO_CASE(VK_NOT_READY)
        IMPASTO_CASE(VK_TIMEOUT)
        IMPASTO_CASE(VK_INCOMPLETE)
        IMPASTO_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
        IMPASTO_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
        IMPASTO_CASE(VK_ERROR_INITIALIZATION_FAILED)
        IMPASTO_CASE(VK_ERROR_DEVICE_LOST)
        IMPASTO_CASE(VK_ERROR_MEMORY_MAP_FAILED)
        IMPASTO_CASE(VK_ERROR_LAYER_NOT_PRESENT)
        IMPASTO_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
        IMPASTO_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
        IMPASTO_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
        IMPASTO_CASE(VK_ERROR_TOO_MANY_OBJECTS)
        IMPASTO_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
        IMPASTO_CASE(VK_ERROR_FRAGMENTED_POOL)
        IMPASTO_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
#undef IMPASTO_CASE
        default: return "VkResult error";
    }
}

std::string VulkanError::hint(VkResult r) {
    switch (r) {
        case VK_ERROR_INCOMPATIBLE_DRIVER:
            return " (no Vulkan driver found: install mesa-vulkan-drivers for the CPU driver lavapipe)";
        case VK_ERROR_OUT_OF_DEVICE_MEMORY:
            return " (the frame needs more GPU memory than the device has: try a smaller --size)";
        case VK_ERROR_DEVICE_LOST: return " (the GPU reset or the driver crashed)";
        default: return "";
    }
}

}  // namespace impasto::gpu
