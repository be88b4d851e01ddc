// Fragment shader invocations counted per draw, for the benchmark's shaded-lanes figures.
#pragma once

#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/context.hpp"
#include "gpu/handle.hpp"

namespace impasto {

// A pipeline-statistics query pool counting fragment shader invocations, one query per slot; a
// null pool where the device lacks the pipelineStatisticsQuery feature (every count reads 0).
class FragmentQueries {
public:
    FragmentQueries(const gpu::Context& ctx, uint32_t slots);
    FragmentQueries(const FragmentQueries&) = delete;
    FragmentQueries& operator=(const FragmentQueries&) = delete;

    // The reset outside a rendering instance, in the command buffer of the submission that then
    // begins and ends the query, both inside that rendering instance.
    void reset(VkCommandBuffer cmd, uint32_t slot);
    void begin(VkCommandBuffer cmd, uint32_t slot);
    void end(VkCommandBuffer cmd, uint32_t slot);
    // After the fence of the submission that recorded the slot; 0 if never recorded or unsupported.
    uint64_t result(uint32_t slot) const;

private:
    const gpu::Context& ctx_;
    gpu::QueryPoolHandle pool_;
    std::vector<bool> recorded_;
};

}  // namespace impasto
