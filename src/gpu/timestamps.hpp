// GPU timestamps around named passes, read back after the fence (Granite's habit): 64-bit results,
// tick differences masked to timestampValidBits, converted with timestampPeriod.
//
// On a CPU driver each timestamp is followed by an execution barrier. lavapipe hands a timestamp to
// llvmpipe's current scene, which takes the time when that scene is next flushed, not where the
// timestamp stands: a compute dispatch runs at once, so the begin stamp of its pass was taken after
// it and the pass read ~0 (the tensor field's passes summed to 7 ms while the submission took 60-90
// ms at 1024x768). A barrier flushes there and then. A GPU needs no such thing, and a barrier would
// serialise its work, so it gets none.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/commands.hpp"
#include "gpu/context.hpp"
#include "gpu/handle.hpp"

namespace impasto::gpu {

class GpuTimer {
public:
    GpuTimer(const Context& ctx, uint32_t maxPasses);
    GpuTimer(const GpuTimer&) = delete;
    GpuTimer& operator=(const GpuTimer&) = delete;

    void reset(VkCommandBuffer cmd);  // record before the first pass of a submission
    uint32_t begin(VkCommandBuffer cmd, const char* name);
    void end(VkCommandBuffer cmd, uint32_t pass);
    // After the submission's fence: milliseconds per pass, in recording order.
    std::vector<std::pair<std::string, double>> results() const;

private:
    void stamp(VkCommandBuffer cmd, uint32_t query);

    const Context& ctx_;
    QueryPoolHandle pool_;
    uint32_t capacity_;
    std::vector<std::string> names_;
    uint64_t validMask_;
    bool settleEachStamp_;  // a CPU driver: see the top of this file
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
