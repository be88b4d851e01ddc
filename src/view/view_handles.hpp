// Owning handles of the window's Vulkan objects, as gpu/handle.hpp owns the painter's: the swapchain
// and its kin are extension objects the core's dispatch does not carry, so these destroy through the
// loader's own entry points.
#pragma once

#include <utility>

#include <vulkan/vulkan.h>

namespace impasto::view {

template <class Parent, class T, void (*Destroy)(Parent, T, const VkAllocationCallbacks*)>
class Owned {
public:
    Owned() = default;
    explicit Owned(Parent parent) : parent_(parent) {}
    ~Owned() { reset(); }
    Owned(Owned&& o) noexcept : parent_(o.parent_), handle_(std::exchange(o.handle_, T(VK_NULL_HANDLE))) {}
    Owned& operator=(Owned&& o) noexcept {
        if (this != &o) {
            reset();
            parent_ = o.parent_;
            handle_ = std::exchange(o.handle_, T(VK_NULL_HANDLE));
        }
        return *this;
    }
    Owned(const Owned&) = delete;
    Owned& operator=(const Owned&) = delete;

    T get() const { return handle_; }
    const T* address() const { return &handle_; }
    T* out() {  // where a vkCreate* writes the new object (the old one is destroyed first)
        reset();
        return &handle_;
    }
    void reset() {
        if (handle_ != T(VK_NULL_HANDLE)) Destroy(parent_, handle_, nullptr);
        handle_ = T(VK_NULL_HANDLE);
    }

private:
    Parent parent_ = VK_NULL_HANDLE;
    T handle_ = T(VK_NULL_HANDLE);
};

using SurfaceHandle = Owned<VkInstance, VkSurfaceKHR, vkDestroySurfaceKHR>;
using SwapchainHandle = Owned<VkDevice, VkSwapchainKHR, vkDestroySwapchainKHR>;
using ImageViewHandle = Owned<VkDevice, VkImageView, vkDestroyImageView>;
using RenderPassHandle = Owned<VkDevice, VkRenderPass, vkDestroyRenderPass>;
using FramebufferHandle = Owned<VkDevice, VkFramebuffer, vkDestroyFramebuffer>;
using SemaphoreHandle = Owned<VkDevice, VkSemaphore, vkDestroySemaphore>;
using FenceHandle = Owned<VkDevice, VkFence, vkDestroyFence>;
using CommandPoolHandle = Owned<VkDevice, VkCommandPool, vkDestroyCommandPool>;
using DescriptorPoolHandle = Owned<VkDevice, VkDescriptorPool, vkDestroyDescriptorPool>;

}  // namespace impasto::view
