#include "gpu/commands.hpp"

#include <atomic>
#include <cstdint>
#include <string>

#include "gpu/check.hpp"

namespace impasto::gpu {

CommandRecorder::CommandRecorder(const Context& ctx) : ctx_(ctx), pool_(ctx), fence_(ctx) {
    VkCommandPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    poolInfo.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    poolInfo.queueFamilyIndex = ctx.queueFamily();
    check(ctx_.vk().CreateCommandPool(ctx.device(), &poolInfo, nullptr, pool_.out()), "creating a command pool");

    VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
    alloc.commandPool = pool_.get();
    alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    alloc.commandBufferCount = 1;
    check(ctx_.vk().AllocateCommandBuffers(ctx.device(), &alloc, &cmd_), "allocating a command buffer");
    // A dispatchable handle made through a dispatch below the loader's (a layer's, or the driver's own
    // vkGetDeviceProcAddr) carries no loader dispatch pointer yet; the layers below find their state by
    // it. It is the device's, as the loader's own vkAllocateCommandBuffers and vkSetDeviceLoaderData set it.
    *reinterpret_cast<void**>(cmd_) = *reinterpret_cast<void* const*>(ctx.device());

    VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    fenceInfo.flags = VK_FENCE_CREATE_SIGNALED_BIT;
    check(ctx_.vk().CreateFence(ctx.device(), &fenceInfo, nullptr, fence_.out()), "creating a fence");
}

namespace {

constexpr uint64_t kTimeoutNs = 120ull * 1000 * 1000 * 1000;

}  // namespace

CommandRecorder::~CommandRecorder() {
    // Bounded: a lost device must not turn the error path into a hang.
    if (pending_) ctx_.vk().WaitForFences(ctx_.device(), 1, fence_.address(), VK_TRUE, kTimeoutNs);
}

VkCommandBuffer CommandRecorder::begin() {
    if (pending_) wait("the previous submission");
    check(ctx_.vk().ResetCommandBuffer(cmd_, 0), "resetting a command buffer");
    VkCommandBufferBeginInfo info{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    info.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    check(ctx_.vk().BeginCommandBuffer(cmd_, &info), "beginning a command buffer");
    return cmd_;
}

void CommandRecorder::submit(const char* what) {
    std::string stage = std::string(" (") + what + ")";
    check(ctx_.vk().EndCommandBuffer(cmd_), ("recording commands" + stage).c_str());
    if (ctx_.submissionFails()) throw VulkanError(VK_ERROR_DEVICE_LOST, "submitting to the GPU" + stage);
    check(ctx_.vk().ResetFences(ctx_.device(), 1, fence_.address()), "resetting a fence");
    VkSubmitInfo submit{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submit.commandBufferCount = 1;
    submit.pCommandBuffers = &cmd_;
    // Until this succeeds nothing will signal the fence, so nothing may wait for it.
    check(ctx_.vk().QueueSubmit(ctx_.queue(), 1, &submit, fence_.get()), ("submitting to the GPU" + stage).c_str());
    pending_ = true;
}

void CommandRecorder::wait(const char* what) {
    std::string stage = std::string(" (") + what + ")";
    if (!pending_) return;
    // A bounded wait: a hung device becomes an error naming the stage, not a hang.
    VkResult r = ctx_.vk().WaitForFences(ctx_.device(), 1, fence_.address(), VK_TRUE, kTimeoutNs);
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
