// One owning handle of a device's Vulkan object: destroyed through its context's dispatch when it
// goes, so a class holds its objects as members and a constructor that throws half-way frees what
// it had made.
#pragma once

#include <utility>

#include "gpu/context.hpp"

namespace impasto::gpu {

template <class T, auto Destroy>  // Destroy: the Dispatch member that destroys a T (&Dispatch::DestroyFence)
class DeviceHandle {
public:
    DeviceHandle() = default;
    explicit DeviceHandle(const Context& ctx) : ctx_(&ctx) {}
    ~DeviceHandle() { reset(); }
    DeviceHandle(DeviceHandle&& o) noexcept : ctx_(o.ctx_), handle_(std::exchange(o.handle_, T(VK_NULL_HANDLE))) {}
    DeviceHandle& operator=(DeviceHandle&& o) noexcept {
        if (this != &o) {
            reset();
            ctx_ = o.ctx_;
            handle_ = std::exchange(o.handle_, T(VK_NULL_HANDLE));
        }
        return *this;
    }
    DeviceHandle(const DeviceHandle&) = delete;
    DeviceHandle& operator=(const DeviceHandle&) = delete;

    T get() const { return handle_; }
    const T* address() const { return &handle_; }
    // Where a vkCreate* writes the new object (the old one is destroyed first).
    T* out() {
        reset();
        return &handle_;
    }
    void reset() {
        if (handle_ != T(VK_NULL_HANDLE)) (ctx_->vk().*Destroy)(ctx_->device(), handle_, nullptr);
        handle_ = T(VK_NULL_HANDLE);
    }

private:
    const Context* ctx_ = nullptr;
    T handle_ = T(VK_NULL_HANDLE);
};

using CommandPoolHandle = DeviceHandle<VkCommandPool, &Dispatch::DestroyCommandPool>;
using DescriptorPoolHandle = DeviceHandle<VkDescriptorPool, &Dispatch::DestroyDescriptorPool>;
using DescriptorSetLayoutHandle = DeviceHandle<VkDescriptorSetLayout, &Dispatch::DestroyDescriptorSetLayout>;
using EventHandle = DeviceHandle<VkEvent, &Dispatch::DestroyEvent>;
using FenceHandle = DeviceHandle<VkFence, &Dispatch::DestroyFence>;
using FramebufferHandle = DeviceHandle<VkFramebuffer, &Dispatch::DestroyFramebuffer>;
using ImageViewHandle = DeviceHandle<VkImageView, &Dispatch::DestroyImageView>;
using PipelineHandle = DeviceHandle<VkPipeline, &Dispatch::DestroyPipeline>;
using PipelineLayoutHandle = DeviceHandle<VkPipelineLayout, &Dispatch::DestroyPipelineLayout>;
using QueryPoolHandle = DeviceHandle<VkQueryPool, &Dispatch::DestroyQueryPool>;
using RenderPassHandle = DeviceHandle<VkRenderPass, &Dispatch::DestroyRenderPass>;
using SamplerHandle = DeviceHandle<VkSampler, &Dispatch::DestroySampler>;
using SemaphoreHandle = DeviceHandle<VkSemaphore, &Dispatch::DestroySemaphore>;
using ShaderModuleHandle = DeviceHandle<VkShaderModule, &Dispatch::DestroyShaderModule>;

}  // namespace impasto::gpu
