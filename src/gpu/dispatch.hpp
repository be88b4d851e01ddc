// Every Vulkan function the library calls, resolved through the vkGetInstanceProcAddr and
// vkGetDeviceProcAddr it is given: the loader's for its own device, a host engine's, or the next
// layer's inside a Vulkan layer. The library calls none of the loader's other exports (the core rooms
// compile with VK_NO_PROTOTYPES), so it runs on handles that only its host's dispatch knows, such as a
// layer's physical devices.
#pragma once

#include <vulkan/vulkan.h>

namespace impasto::gpu {

// Before an instance: what creates one.
#define IMPASTO_VK_GLOBAL_FUNCTIONS(X) \
    X(CreateInstance)                  \
    X(EnumerateInstanceLayerProperties) \
    X(EnumerateInstanceExtensionProperties)

// Of an instance and its physical devices.
#define IMPASTO_VK_INSTANCE_FUNCTIONS(X)      \
    X(DestroyInstance)                        \
    X(EnumeratePhysicalDevices)               \
    X(EnumerateDeviceExtensionProperties)     \
    X(GetPhysicalDeviceFeatures)              \
    X(GetPhysicalDeviceFormatProperties)      \
    X(GetPhysicalDeviceMemoryProperties)      \
    X(GetPhysicalDeviceProperties)            \
    X(GetPhysicalDeviceProperties2)           \
    X(GetPhysicalDeviceQueueFamilyProperties) \
    X(CreateDevice)

// Of a device, its queues and command buffers.
#define IMPASTO_VK_DEVICE_FUNCTIONS(X) \
    X(AllocateCommandBuffers)          \
    X(AllocateDescriptorSets)          \
    X(AllocateMemory)                  \
    X(BeginCommandBuffer)              \
    X(BindBufferMemory)                \
    X(BindImageMemory)                 \
    X(CmdBeginQuery)                   \
    X(CmdBindDescriptorSets)           \
    X(CmdBindIndexBuffer)              \
    X(CmdBindPipeline)                 \
    X(CmdBlitImage)                    \
    X(CmdCopyBuffer)                   \
    X(CmdCopyBufferToImage)            \
    X(CmdCopyImageToBuffer)            \
    X(CmdDispatch)                     \
    X(CmdDraw)                         \
    X(CmdDrawIndexed)                  \
    X(CmdEndQuery)                     \
    X(CmdFillBuffer)                   \
    X(CmdPipelineBarrier)              \
    X(CmdPushConstants)                \
    X(CmdResetQueryPool)               \
    X(CmdSetScissor)                   \
    X(CmdSetViewport)                  \
    X(CreateBuffer)                    \
    X(CreateCommandPool)               \
    X(CreateComputePipelines)          \
    X(CreateDescriptorPool)            \
    X(CreateDescriptorSetLayout)       \
    X(CreateEvent)                     \
    X(CreateFence)                     \
    X(CreateFramebuffer)               \
    X(CreateGraphicsPipelines)         \
    X(CreateImage)                     \
    X(CreateImageView)                 \
    X(CreatePipelineLayout)            \
    X(CreateQueryPool)                 \
    X(CreateRenderPass)                \
    X(CreateSampler)                   \
    X(CreateSemaphore)                 \
    X(CreateShaderModule)              \
    X(DestroyBuffer)                   \
    X(DestroyCommandPool)              \
    X(DestroyDescriptorPool)           \
    X(DestroyDescriptorSetLayout)      \
    X(DestroyDevice)                   \
    X(DestroyEvent)                    \
    X(DestroyFence)                    \
    X(DestroyFramebuffer)              \
    X(DestroyImage)                    \
    X(DestroyImageView)                \
    X(DestroyPipeline)                 \
    X(DestroyPipelineLayout)           \
    X(DestroyQueryPool)                \
    X(DestroyRenderPass)               \
    X(DestroySampler)                  \
    X(DestroySemaphore)                \
    X(DestroyShaderModule)             \
    X(DeviceWaitIdle)                  \
    X(EndCommandBuffer)                \
    X(FreeMemory)                      \
    X(GetBufferMemoryRequirements)     \
    X(GetDeviceQueue)                  \
    X(GetEventStatus)                  \
    X(GetImageMemoryRequirements)      \
    X(GetQueryPoolResults)             \
    X(MapMemory)                       \
    X(QueueSubmit)                     \
    X(ResetCommandBuffer)              \
    X(ResetEvent)                      \
    X(ResetFences)                     \
    X(UpdateDescriptorSets)            \
    X(WaitForFences)

struct Dispatch {
#define IMPASTO_VK_MEMBER(name) PFN_vk##name name = nullptr;
    IMPASTO_VK_GLOBAL_FUNCTIONS(IMPASTO_VK_MEMBER)
    IMPASTO_VK_INSTANCE_FUNCTIONS(IMPASTO_VK_MEMBER)
    IMPASTO_VK_DEVICE_FUNCTIONS(IMPASTO_VK_MEMBER)
#undef IMPASTO_VK_MEMBER
    PFN_vkGetInstanceProcAddr GetInstanceProcAddr = nullptr;
    PFN_vkGetDeviceProcAddr GetDeviceProcAddr = nullptr;

    // The functions that create an instance, for an own one only: a host's or a layer's dispatch is
    // not asked for them (a layer below may not answer vkGetInstanceProcAddr(VK_NULL_HANDLE, ...)).
    void loadGlobal(PFN_vkGetInstanceProcAddr getInstanceProcAddr);
    // Each throws Error naming the first function the driver does not provide.
    void loadInstance(VkInstance instance, PFN_vkGetInstanceProcAddr getInstanceProcAddr);
    void loadDevice(VkDevice device, PFN_vkGetDeviceProcAddr getDeviceProcAddr);  // after loadInstance
};

}  // namespace impasto::gpu
