#include "paint/fragment_queries.hpp"

#include "gpu/check.hpp"

namespace impasto {

FragmentQueries::FragmentQueries(const gpu::Context& ctx, uint32_t slots) : ctx_(ctx), pool_(ctx), recorded_(slots, false) {
    if (!ctx.pipelineStatistics()) return;
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_PIPELINE_STATISTICS;
    info.queryCount = slots;
    info.pipelineStatistics = VK_QUERY_PIPELINE_STATISTIC_FRAGMENT_SHADER_INVOCATIONS_BIT;
    gpu::check(ctx_.vk().CreateQueryPool(ctx.device(), &info, nullptr, pool_.out()), "creating the fragment count query pool");
}

void FragmentQueries::reset(VkCommandBuffer cmd, uint32_t slot) {
    if (pool_.get()) ctx_.vk().CmdResetQueryPool(cmd, pool_.get(), slot, 1);
}

void FragmentQueries::begin(VkCommandBuffer cmd, uint32_t slot) {
    if (!pool_.get()) return;
    ctx_.vk().CmdBeginQuery(cmd, pool_.get(), slot, 0);
    recorded_[slot] = true;
}

void FragmentQueries::end(VkCommandBuffer cmd, uint32_t slot) {
    if (pool_.get()) ctx_.vk().CmdEndQuery(cmd, pool_.get(), slot);
}

uint64_t FragmentQueries::result(uint32_t slot) const {
    if (!pool_.get() || !recorded_[slot]) return 0;
    uint64_t count = 0;
    gpu::check(ctx_.vk().GetQueryPoolResults(ctx_.device(), pool_.get(), slot, 1, sizeof(count), &count, sizeof(count),
                                     VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
               "reading the fragment count");
    return count;
}

}  // namespace impasto
