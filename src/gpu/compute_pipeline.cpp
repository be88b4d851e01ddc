#include "gpu/compute_pipeline.hpp"

#include <string>

#include "gpu/check.hpp"
#include "gpu/shaders.hpp"

namespace impasto::gpu {

ShaderModuleHandle createShaderModule(const Context& ctx, const char* name) {
    auto code = shaderCode(name);
    VkShaderModuleCreateInfo info{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    info.codeSize = code.size() * sizeof(uint32_t);
    info.pCode = code.data();
    ShaderModuleHandle module(ctx);
    check(ctx.vk().CreateShaderModule(ctx.device(), &info, nullptr, module.out()),
          (std::string("creating shader module ") + name).c_str());
    return module;
}

DescriptorPool::DescriptorPool(const Context& ctx, uint32_t maxSets, uint32_t maxBuffers, uint32_t maxSamplers)
    : ctx_(ctx), pool_(ctx) {
    VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, maxBuffers},
                                     {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, maxSamplers}};
    VkDescriptorPoolCreateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    info.maxSets = maxSets;
    info.poolSizeCount = maxSamplers ? 2 : 1;
    info.pPoolSizes = sizes;
    check(ctx_.vk().CreateDescriptorPool(ctx.device(), &info, nullptr, pool_.out()), "creating a descriptor pool");
}

VkDescriptorSet DescriptorPool::allocate(VkDescriptorSetLayout layout) {
    VkDescriptorSetAllocateInfo info{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    info.descriptorPool = pool_.get();
    info.descriptorSetCount = 1;
    info.pSetLayouts = &layout;
    VkDescriptorSet set = VK_NULL_HANDLE;
    check(ctx_.vk().AllocateDescriptorSets(ctx_.device(), &info, &set), "allocating a descriptor set");
    return set;
}

void writeBufferSet(const Context& ctx, VkDescriptorSet set, std::initializer_list<const Buffer*> buffers) {
    std::vector<VkDescriptorBufferInfo> infos;
    std::vector<VkWriteDescriptorSet> writes;
    infos.reserve(buffers.size());
    uint32_t binding = 0;
    for (const Buffer* b : buffers) {
        infos.push_back({b->handle(), 0, VK_WHOLE_SIZE});
        VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
        w.dstSet = set;
        w.dstBinding = binding++;
        w.descriptorCount = 1;
        w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        w.pBufferInfo = &infos.back();
        writes.push_back(w);
    }
    ctx.vk().UpdateDescriptorSets(ctx.device(), uint32_t(writes.size()), writes.data(), 0, nullptr);
}

ComputePipeline::ComputePipeline(const Context& ctx, const char* shader, uint32_t bufferCount,
                                 uint32_t pushConstantBytes, std::initializer_list<int32_t> specialization)
    : ctx_(ctx), pushBytes_(pushConstantBytes), setLayout_(ctx), layout_(ctx), pipeline_(ctx) {
    std::vector<VkDescriptorSetLayoutBinding> bindings(bufferCount);
    for (uint32_t i = 0; i < bufferCount; ++i)
        bindings[i] = {i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    VkDescriptorSetLayoutCreateInfo setInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    setInfo.bindingCount = bufferCount;
    setInfo.pBindings = bindings.data();
    check(ctx_.vk().CreateDescriptorSetLayout(ctx.device(), &setInfo, nullptr, setLayout_.out()), "creating a descriptor layout");

    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, pushConstantBytes};
    VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layoutInfo.setLayoutCount = 1;
    layoutInfo.pSetLayouts = setLayout_.address();
    layoutInfo.pushConstantRangeCount = pushConstantBytes ? 1 : 0;
    layoutInfo.pPushConstantRanges = &range;
    check(ctx_.vk().CreatePipelineLayout(ctx.device(), &layoutInfo, nullptr, layout_.out()), "creating a pipeline layout");

    const ShaderModuleHandle module = createShaderModule(ctx, shader);
    VkComputePipelineCreateInfo info{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    info.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    info.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    info.stage.module = module.get();
    info.stage.pName = "main";
    const std::vector<int32_t> values(specialization);
    std::vector<VkSpecializationMapEntry> entries;
    for (uint32_t i = 0; i < values.size(); ++i) entries.push_back({i, i * uint32_t(sizeof(int32_t)), sizeof(int32_t)});
    const VkSpecializationInfo constants{uint32_t(entries.size()), entries.data(), values.size() * sizeof(int32_t),
                                         values.data()};
    if (!values.empty()) info.stage.pSpecializationInfo = &constants;
    info.layout = layout_.get();
    check(ctx_.vk().CreateComputePipelines(ctx.device(), VK_NULL_HANDLE, 1, &info, nullptr, pipeline_.out()),
          (std::string("creating compute pipeline ") + shader).c_str());
    ctx.setName(VK_OBJECT_TYPE_PIPELINE, uint64_t(pipeline_.get()), shader);
}

void ComputePipeline::dispatch(VkCommandBuffer cmd, VkDescriptorSet set, const void* push, uint32_t x,
                               uint32_t y) const {
    ctx_.vk().CmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline_.get());
    ctx_.vk().CmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout_.get(), 0, 1, &set, 0, nullptr);
    if (pushBytes_) ctx_.vk().CmdPushConstants(cmd, layout_.get(), VK_SHADER_STAGE_COMPUTE_BIT, 0, pushBytes_, push);
    ctx_.vk().CmdDispatch(cmd, (x + kLocalSize - 1) / kLocalSize, (y + kLocalSize - 1) / kLocalSize, 1);
}

}  // namespace impasto::gpu
