// A compute pipeline whose bindings are all storage buffers (binding i = buffer i), with push
// constants; descriptor sets are allocated once per buffer combination and reused every frame.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <vector>

#include <vulkan/vulkan.h>

#include "gpu/context.hpp"
#include "gpu/handle.hpp"
#include "gpu/resources.hpp"
#include "gpu/shader_constants.h"

namespace impasto::gpu {

class DescriptorPool {
public:
    DescriptorPool(const Context& ctx, uint32_t maxSets, uint32_t maxBuffers, uint32_t maxSamplers = 0);
    DescriptorPool(const DescriptorPool&) = delete;
    DescriptorPool& operator=(const DescriptorPool&) = delete;
    VkDescriptorSet allocate(VkDescriptorSetLayout layout);

private:
    const Context& ctx_;
    DescriptorPoolHandle pool_;
};

// Points binding i of a set at buffers[i] (whole buffer).
void writeBufferSet(const Context& ctx, VkDescriptorSet set, std::initializer_list<const Buffer*> buffers);

class ComputePipeline {
public:
    // specialization: the values of the shader's specialization constants 0, 1, ... (32 bits each;
    // a bool's is 0 or 1). Left out, each keeps the default the shader declares.
    ComputePipeline(const Context& ctx, const char* shader, uint32_t bufferCount, uint32_t pushConstantBytes,
                    std::initializer_list<int32_t> specialization = {});
    ComputePipeline(const ComputePipeline&) = delete;
    ComputePipeline& operator=(const ComputePipeline&) = delete;

    VkDescriptorSetLayout setLayout() const { return setLayout_.get(); }
    // Binds, pushes constants and dispatches enough groups of the shader's local size to cover x*y.
    void dispatch(VkCommandBuffer cmd, VkDescriptorSet set, const void* push, uint32_t x, uint32_t y) const;

private:
    const Context& ctx_;
    uint32_t pushBytes_;
    DescriptorSetLayoutHandle setLayout_;
    PipelineLayoutHandle layout_;
    PipelineHandle pipeline_;
};

ShaderModuleHandle createShaderModule(const Context& ctx, const char* name);

}  // namespace impasto::gpu
