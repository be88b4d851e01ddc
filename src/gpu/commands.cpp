#include "gpu/commands.hpp"

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "gpu/check.hpp"

namespace impasto::gpu {

CommandRecorder::CommandRecorder(const Context& ctx) : ctx_(ctx) {
    VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    poolInfo.queueFamilyIndex = ctx.queueFamily();
    check(vkCreateCommandPool(ctx.device(), &poolInfo, nullptr, &pool_), "creating a command pool");

    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = pool_;
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    check(vkAllocateCommandBuffers(ctx.device(), &alloc, &cmd_), "allocating a command buffer");

    VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    fenceInfo.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    check(vkCreateFence(ctx.device(), &fenceInfo, nullptr, &fence_), "creating a fence");
}

namespace {

constexpr uint64_t kTimeoutNs = 120ull * 1000 * 1000 * 1000;

// IMPASTO_FAULT_DEVICE_LOST_AT=N: from the N-th queue submission of the process on (1-based), submitting
// fails as it does after a real device loss, so that path (an error naming the stage, the frames painted
// so far kept, no hang) can be tested on any driver.
bool deviceLostInjected() {
    static const long at = [] {
        const char* v = std::getenv("IMPASTO_FAULT_DEVICE_LOST_AT");
        return v ? std::strtol(v, nullptr, 10) : 0L;
    }();
    static std::atomic<long> submissions{0};
    return at > 0 && ++submissions >= at;
}

}  // namespace

CommandRecorder::~CommandRecorder() {
    // Bounded: a lost device must not turn the error path into a hang.
    if (pending_) vkWaitForFences(ctx_.device(), 1, &fence_, VK_TRUE, kTimeoutNs);
    vkDestroyFence(ctx_.device(), fence_, nullptr);
    vkDestroyCommandPool(ctx_.device(), pool_, nullptr);
}

VkCommandBuffer CommandRecorder::begin() {
    if (pending_) wait("the previous submission");
    check(vkResetCommandBuffer(cmd_, 0), "resetting a command buffer");
    VkCommandBufferBeginInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(vkBeginCommandBuffer(cmd_, &info), "beginning a command buffer");
    return cmd_;
}

void CommandRecorder::submit(const char* what) {
    std::string stage = std::string(" (") + what + ")";
    check(vkEndCommandBuffer(cmd_), ("recording commands" + stage).c_str());
    if (deviceLostInjected()) throw VulkanError(VK_ERROR_DEVICE_LOST, "submitting to the GPU" + stage);
    check(vkResetFences(ctx_.device(), 1, &fence_), "resetting a fence");
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd_;
    // Until this succeeds nothing will signal the fence, so nothing may wait for it.
    check(vkQueueSubmit(ctx_.queue(), 1, &submit, fence_), ("submitting to the GPU" + stage).c_str());
    pending_ = true;
}

void CommandRecorder::wait(const char* what) {
    std::string stage = std::string(" (") + what + ")";
    if (!pending_) return;
    // A bounded wait: a hung device becomes an error naming the stage, not a hang.
    VkResult r = vkWaitForFences(ctx_.device(), 1, &fence_, VK_TRUE, kTimeoutNs);
    if (r == VK_TIMEOUT) throw VulkanError(r, "waiting for the GPU" + stage + " for 120 s");
    pending_ = false;  // signalled, or the device is lost: either way nothing more will come
    check(r, ("waiting for the GPU" + stage).c_str());
}

DebugLabel::DebugLabel(const Context& ctx, VkCommandBuffer cmd, const char* name) : ctx_(ctx), cmd_(cmd) {
    if (!ctx.fn().cmdBeginLabel) return;
    VkDebugUtilsLabelEXT label{VK_STRUCTURE_TYPE_DEBUG_UTILS_LABEL_EXT};
    label.pLabelName = name;
    ctx.fn().cmdBeginLabel(cmd, &label);
}

DebugLabel::~DebugLabel() {
    if (ctx_.fn().cmdEndLabel) ctx_.fn().cmdEndLabel(cmd_);
}

}  // namespace impasto::gpu
