// Owning handles of the window's surface and swapchain: extension objects the core's dispatch does not
// carry (gpu/handle.hpp owns every other Vulkan object), so these destroy through the loader's own entry
// points.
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

}  // namespace impasto::view
