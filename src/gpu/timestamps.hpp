// GPU timestamps around named passes, read back after the fence (Granite's habit): 64-bit results,
// tick differences masked to timestampValidBits, converted with timestampPeriod.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/commands.hpp"
#include "gpu/context.hpp"

namespace impasto::gpu {

class GpuTimer {
public:
    GpuTimer(const Context& ctx, uint32_t maxPasses);
    ~GpuTimer();
    GpuTimer(const GpuTimer&) = delete;
    GpuTimer& operator=(const GpuTimer&) = delete;

    void reset(VkCommandBuffer cmd);  // record before the first pass of a submission
    uint32_t begin(VkCommandBuffer cmd, const char* name);
    void end(VkCommandBuffer cmd, uint32_t pass);
    // After the submission's fence: milliseconds per pass, in recording order.
    std::vector<std::pair<std::string, double>> results() const;

private:
    const Context& ctx_;
    VkQueryPool pool_ = VK_NULL_HANDLE;
    uint32_t capacity_;
    std::vector<std::string> names_;
    uint64_t validMask_;
};

// A named pass: a debug label plus a timestamp pair, the same name in both.
class TimedPass {
public:
    TimedPass(const Context& ctx, GpuTimer& timer, VkCommandBuffer cmd, const char* name)
        : label_(ctx, cmd, name), timer_(timer), cmd_(cmd), pass_(timer.begin(cmd, name)) {}
    ~TimedPass() { timer_.end(cmd_, pass_); }
    TimedPass(const TimedPass&) = delete;
    TimedPass& operator=(const TimedPass&) = delete;

private:
    DebugLabel label_;
    GpuTimer& timer_;
    VkCommandBuffer cmd_;
    uint32_t pass_;
};

}  // namespace impasto::gpu
