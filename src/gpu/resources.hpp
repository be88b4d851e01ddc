// Buffers and images that Impasto owns (RAII). Host-visible buffers are coherent and stay mapped for
// their life, so no flush or invalidate is ever needed.
#pragma once

#include <cstddef>
#include <utility>

#include <vulkan/vulkan.h>

#include "gpu/context.hpp"

namespace impasto::gpu {

enum class MemoryUse { Device, Upload, Readback };

class Buffer {
public:
    Buffer() = default;
    Buffer(const Context& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryUse use, const char* name);
    ~Buffer() { reset(); }
    Buffer(Buffer&& o) noexcept { *this = std::move(o); }
    Buffer& operator=(Buffer&& o) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    VkBuffer handle() const { return buffer_; }
    VkDeviceSize size() const { return size_; }
    void* mapped() const { return mapped_; }
    template <class T> T* as() const { return static_cast<T*>(mapped_); }
    explicit operator bool() const { return buffer_ != VK_NULL_HANDLE; }

private:
    void create(const Context& ctx, VkBufferUsageFlags usage, MemoryUse use, const char* name);
    void reset();
    const Dispatch* vk_ = nullptr;
    VkDevice device_ = VK_NULL_HANDLE;
    VkBuffer buffer_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkDeviceSize size_ = 0;
    void* mapped_ = nullptr;
    MemoryLedger* ledger_ = nullptr;  // where allocated_ is given back
    VkDeviceSize allocated_ = 0;
};

// The aspect of an image of this format: depth for the depth formats Impasto uses, else colour.
inline VkImageAspectFlags aspectOf(VkFormat format) {
    return format == VK_FORMAT_D32_SFLOAT || format == VK_FORMAT_D16_UNORM ? VK_IMAGE_ASPECT_DEPTH_BIT
                                                                           : VK_IMAGE_ASPECT_COLOR_BIT;
}

class Image {
public:
    Image() = default;
    Image(const Context& ctx, uint32_t width, uint32_t height, uint32_t layers, VkFormat format,
          VkImageUsageFlags usage, const char* name);
    ~Image() { reset(); }
    Image(Image&& o) noexcept { *this = std::move(o); }
    Image& operator=(Image&& o) noexcept;
    Image(const Image&) = delete;
    Image& operator=(const Image&) = delete;

    VkImage handle() const { return image_; }
    VkImageView view() const { return view_; }
    VkFormat format() const { return format_; }
    uint32_t width() const { return width_; }
    uint32_t height() const { return height_; }
    uint32_t layers() const { return layers_; }
    explicit operator bool() const { return image_ != VK_NULL_HANDLE; }

private:
    void create(const Context& ctx, VkImageUsageFlags usage, const char* name);
    void reset();
    const Dispatch* vk_ = nullptr;
    VkDevice device_ = VK_NULL_HANDLE;
    VkImage image_ = VK_NULL_HANDLE;
    VkImageView view_ = VK_NULL_HANDLE;
    VkDeviceMemory memory_ = VK_NULL_HANDLE;
    VkFormat format_ = VK_FORMAT_UNDEFINED;
    uint32_t width_ = 0, height_ = 0, layers_ = 1;
    MemoryLedger* ledger_ = nullptr;
    VkDeviceSize allocated_ = 0;
};

}  // namespace impasto::gpu
