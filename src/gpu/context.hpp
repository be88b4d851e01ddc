// The Vulkan instance, device and queue Impasto runs on: its own ("own device" mode: the CLI, the
// benchmark, the tests) or a host engine's, adopted and never destroyed; the validation canary; and the
// few device functions that are core in 1.3 but extensions in 1.2.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/dispatch.hpp"

namespace impasto::gpu {

// What a context is made with; the library reads no environment (the impasto command maps its
// IMPASTO_* variables onto these: cli/environment.hpp).
struct ContextOptions {
    bool validation = false;         // Khronos validation + synchronization validation
    std::string device;              // "" = best device; else an index ("0") or a substring of the device name
    uint64_t memoryBudgetBytes = 0;  // 0 = the device's own limit
    // Fault injection: from this queue submission of the context on (1-based; 0 = never), submitting fails
    // as it does after a real device loss, so that path can be tested on any driver.
    uint64_t deviceLostAtSubmission = 0;
    PFN_vkGetInstanceProcAddr getInstanceProcAddr = nullptr;  // null = the Vulkan loader's
    // For a program that also presents (impasto view): the instance and device extensions it needs
    // (a device without them is not picked), and a test the queue family must pass besides graphics
    // and compute (e.g. that it can present to the window system).
    std::vector<std::string> instanceExtensions, deviceExtensions;
    std::function<bool(VkInstance, VkPhysicalDevice, uint32_t family)> queueFilter;
};

// The device memory Impasto's buffers and images hold, against an optional budget. Going over the budget
// fails exactly as the driver's own VK_ERROR_OUT_OF_DEVICE_MEMORY does, so the out-of-memory path (a clear
// error naming what was being allocated, nothing leaked) can be tested on any device.
class MemoryLedger {
public:
    explicit MemoryLedger(uint64_t budgetBytes) : budget_(budgetBytes) {}
    void take(uint64_t bytes, const std::string& what);  // throws VulkanError(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    void give(uint64_t bytes) { used_ -= bytes; }
    uint64_t used() const { return used_; }
    uint64_t budget() const { return budget_; }

private:
    uint64_t budget_;
    std::atomic<uint64_t> used_{0};
};

// A host engine's device, adopted as it is (impasto::PostProcessDesc carries these).
struct HostDevice {
    VkInstance instance = VK_NULL_HANDLE;
    VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
    VkDevice device = VK_NULL_HANDLE;
    uint32_t queueFamily = 0;
    VkQueue queue = VK_NULL_HANDLE;
    uint32_t apiVersion = 0;
    const VkPhysicalDeviceFeatures2* enabledFeatures = nullptr;
    PFN_vkGetInstanceProcAddr getInstanceProcAddr = nullptr;
    PFN_vkGetDeviceProcAddr getDeviceProcAddr = nullptr;
};

// Device-level entry points resolved for either Vulkan 1.3 core or the KHR extensions on 1.2.
struct DeviceFunctions {
    PFN_vkCmdPipelineBarrier2 cmdPipelineBarrier2 = nullptr;
    PFN_vkCmdWriteTimestamp2 cmdWriteTimestamp2 = nullptr;
    PFN_vkCmdSetEvent2 cmdSetEvent2 = nullptr;
    PFN_vkCmdBeginRendering cmdBeginRendering = nullptr;
    PFN_vkCmdEndRendering cmdEndRendering = nullptr;
    PFN_vkCmdBeginDebugUtilsLabelEXT cmdBeginLabel = nullptr;  // null without VK_EXT_debug_utils
    PFN_vkCmdEndDebugUtilsLabelEXT cmdEndLabel = nullptr;
    PFN_vkSetDebugUtilsObjectNameEXT setObjectName = nullptr;
};

class Context {
public:
    explicit Context(const ContextOptions& options = {});
    // Adopts the host's device: checks it can run Impasto (throws Error naming what is missing) and
    // destroys none of its handles. Validation is the host's: its layers and messenger see our calls.
    explicit Context(const HostDevice& host, const ContextOptions& options = {});
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    VkInstance instance() const { return instance_; }
    VkPhysicalDevice physicalDevice() const { return physical_; }
    VkDevice device() const { return device_; }
    VkQueue queue() const { return queue_; }
    uint32_t queueFamily() const { return queueFamily_; }
    const VkPhysicalDeviceProperties& properties() const { return properties_; }
    const DeviceFunctions& fn() const { return fn_; }
    // Every other Vulkan function, through the dispatch this context was made with.
    const Dispatch& vk() const { return vk_; }
    std::string deviceName() const { return properties_.deviceName; }
    std::string driverDescription() const { return driverInfo_; }
    bool validationEnabled() const { return validation_; }
    bool ownsDevice() const { return owned_; }
    // pipelineStatisticsQuery is enabled on the device (fragment counts for the benchmark).
    bool pipelineStatistics() const { return pipelineStatistics_; }

    uint32_t findMemoryType(uint32_t typeBits, VkMemoryPropertyFlags wanted) const;
    MemoryLedger& memoryLedger() const { return *ledger_; }
    // Counts a queue submission: true once ContextOptions::deviceLostAtSubmission is reached.
    bool submissionFails() const { return lostAt_ > 0 && ++submissions_ >= lostAt_; }
    void setName(VkObjectType type, uint64_t handle, const char* name) const;

    // Validation messages (warnings and errors) seen by the debug messenger of any Context so far.
    // Tests assert this stays 0: the "validation canary".
    static uint64_t validationMessageCount();

private:
    void createInstance(PFN_vkGetInstanceProcAddr getInstanceProcAddr, const std::vector<std::string>& extraExtensions);
    void destroyOwned();
    void pickPhysicalDevice(const ContextOptions& options);
    void createDevice(const std::vector<std::string>& extraExtensions);
    void readProperties();
    void loadDeviceFunctions();

    bool owned_ = true;
    bool validation_ = false;
    bool debugUtils_ = false;
    bool pipelineStatistics_ = false;
    VkInstance instance_ = VK_NULL_HANDLE;
    VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
    VkPhysicalDevice physical_ = VK_NULL_HANDLE;
    VkPhysicalDeviceProperties properties_{};
    VkPhysicalDeviceMemoryProperties memory_{};
    std::string driverInfo_;
    uint32_t apiVersion_ = 0;
    VkDevice device_ = VK_NULL_HANDLE;
    uint32_t queueFamily_ = 0;
    VkQueue queue_ = VK_NULL_HANDLE;
    Dispatch vk_;
    DeviceFunctions fn_;
    std::unique_ptr<MemoryLedger> ledger_;
    uint64_t lostAt_ = 0;
    mutable std::atomic<uint64_t> submissions_{0};
};

// The chain's synchronization2 and dynamicRendering, whichever structs carry them (1.3 core or KHR).
bool hasRequiredFeatures(const VkPhysicalDeviceFeatures2* enabled, std::string* missing);

}  // namespace impasto::gpu
