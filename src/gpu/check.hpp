// Vulkan errors that carry the failing VkResult and what was being done.
#pragma once

#include <string>

#include <vulkan/vulkan.h>

#include "base/error.hpp"

namespace impasto::gpu {

const char* resultName(VkResult r);

class VulkanError : public Error {
public:
    VulkanError(VkResult result, const std::string& doing)
        : Error(doing + " failed: " + resultName(result) + hint(result)), result_(result) {}
    VkResult result() const { return result_; }

private:
    static std::string hint(VkResult r);
    VkResult result_;
};

inline void check(VkResult r, const char* doing) {
    if (r != VK_SUCCESS) throw VulkanError(r, doing);
}

}  // namespace impasto::gpu
