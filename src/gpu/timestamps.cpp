#include "gpu/timestamps.hpp"

#include <vector>

#include "gpu/check.hpp"

namespace impasto::gpu {

GpuTimer::GpuTimer(const Context& ctx, uint32_t maxPasses) : ctx_(ctx), pool_(ctx), capacity_(maxPasses) {
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = 2 * maxPasses;
    check(ctx_.vk().CreateQueryPool(ctx.device(), &info, nullptr, pool_.out()), "creating a timestamp query pool");
    uint32_t n = 0;
    ctx_.vk().GetPhysicalDeviceQueueFamilyProperties(ctx.physicalDevice(), &n, nullptr);
    std::vector<VkQueueFamilyProperties> families(n);
    ctx_.vk().GetPhysicalDeviceQueueFamilyProperties(ctx.physicalDevice(), &n, families.data());
    uint32_t bits = families[ctx.queueFamily()].timestampValidBits;
    validMask_ = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
    settleEachStamp_ = ctx.properties().deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU;
}

void GpuTimer::reset(VkCommandBuffer cmd) {
    ctx_.vk().CmdResetQueryPool(cmd, pool_.get(), 0, 2 * capacity_);
    names_.clear();
}

uint32_t GpuTimer::begin(VkCommandBuffer cmd, const char* name) {
    if (names_.size() >= capacity_) throw Error("internal error: more GPU passes than timestamp slots");
    uint32_t pass = uint32_t(names_.size());
    names_.emplace_back(name);
    stamp(cmd, 2 * pass);
    return pass;
}

void GpuTimer::end(VkCommandBuffer cmd, uint32_t pass) { stamp(cmd, 2 * pass + 1); }

void GpuTimer::stamp(VkCommandBuffer cmd, uint32_t query) {
    ctx_.fn().cmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, pool_.get(), query);
    // An execution dependency only (no memory is made visible), so that the CPU driver takes the time here.
    if (settleEachStamp_)
        ctx_.vk().CmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr,
                             0, nullptr, 0, nullptr);
}

std::vector<std::pair<std::string, double>> GpuTimer::results() const {
    std::vector<std::pair<std::string, double>> out;
    if (names_.empty()) return out;
    std::vector<uint64_t> ticks(2 * names_.size());
    check(ctx_.vk().GetQueryPoolResults(ctx_.device(), pool_.get(), 0, uint32_t(ticks.size()), ticks.size() * sizeof(uint64_t),
                                ticks.data(), sizeof(uint64_t), VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
          "reading GPU timestamps");
    double period = ctx_.properties().limits.timestampPeriod;
    for (size_t i = 0; i < names_.size(); ++i) {
        uint64_t delta = (ticks[2 * i + 1] - ticks[2 * i]) & validMask_;
        out.emplace_back(names_[i], double(delta) * period * 1e-6);
    }
    return out;
}

}  // namespace impasto::gpu
