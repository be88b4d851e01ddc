#include "paint/stroke_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "base/error.hpp"
#include "gpu/barriers.hpp"
#include "gpu/blit.hpp"
#include "gpu/check.hpp"
#include "gpu/commands.hpp"
#include "gpu/shader_constants.h"
#include "paint/brush_layers.hpp"

namespace impasto {
namespace {

constexpr VkFormat kTargetFormat = VK_FORMAT_R8G8B8A8_UNORM;
// The draw-order depth of the opaque-core pass (stroke_interface.glsl): a float, so that each of
// 2^24 quads has a depth of its own.
constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

bool depthSupported(const gpu::Context& ctx) {
    VkFormatProperties props{};
    ctx.vk().GetPhysicalDeviceFormatProperties(ctx.physicalDevice(), kDepthFormat, &props);
    return (props.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT) != 0;
}

struct StrokePush {
    float light[4];
    float shading[4];
    float halfway[4];
    float viewport[2];
};

}  // namespace

StrokeRenderer::StrokeRenderer(const gpu::Context& ctx, uint32_t width, uint32_t height, const BrushAtlas& brushes,
                               const LightParams& light, const gpu::Image& frameImage, uint32_t slots,
                               bool opaqueCores, bool wide)
    : ctx_(ctx),
      width_(width),
      height_(height),
      wide_(wide),
      targetFormat_(wide ? kWideTargetFormat : kTargetFormat),
      light_(light),
      frameImage_(frameImage),
      slots_(std::max(1u, slots)),
      sampler_(ctx),
      setLayout_(ctx),
      layout_(ctx),
      pool_(ctx),
      queries_(ctx, kDraws * std::max(1u, slots)) {
    target_ = gpu::Image(ctx, width, height, 1, targetFormat_,
                         VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT, "canvas");
    if (ctx.ownsDevice())
        readback_ = gpu::Buffer(ctx, VkDeviceSize(width) * height * (wide ? 8 : 4), VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                                gpu::MemoryUse::Readback, "canvas readback");

    VkSamplerCreateInfo s{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
    s.magFilter = VK_FILTER_LINEAR;
    s.minFilter = VK_FILTER_LINEAR;
    // One level: the layers hold each relief level at full resolution (brush_layers.hpp).
    s.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    s.addressModeU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    s.addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    s.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    s.maxLod = 0.f;
    gpu::check(ctx_.vk().CreateSampler(ctx.device(), &s, nullptr, sampler_.out()), "creating the brush sampler");

    uploadBrushes(brushes);
    uploadQuadIndices();
    createLayouts();
    // Curly strokes paint behind their opaque cores' depth where the device has the depth format;
    // without it they paint every fragment, to the same picture.
    const bool cores = opaqueCores && depthSupported(ctx);
    if (cores)
        depth_ = gpu::Image(ctx, width, height, 1, kDepthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                            "opaque-core depth");
    subcurvePipeline_ = createPipeline("stroke.vert", "stroke.frag", cores ? Depth::TestCores : Depth::None);
    if (cores) corePipeline_ = createPipeline("stroke_core.vert", nullptr, Depth::WriteCores);
    straightPipeline_ = createPipeline("straight_stroke.vert", "straight_stroke.frag");
    texturedStraightPipeline_ = createPipeline("straight_stroke.vert", "straight_stroke.frag", Depth::None, true);
}

void StrokeRenderer::prepareLiveColours() {
    if (liveSubcurvePipeline_.get() != VK_NULL_HANDLE) return;
    liveSubcurvePipeline_ = createPipeline("stroke.vert", "stroke.frag",
                                           corePipeline_.get() != VK_NULL_HANDLE ? Depth::TestCores : Depth::None,
                                           false, true);
    liveStraightPipeline_ = createPipeline("straight_stroke.vert", "straight_stroke.frag", Depth::None, false, true);
    liveTexturedStraightPipeline_ = createPipeline("straight_stroke.vert", "straight_stroke.frag", Depth::None, true, true);
}

const gpu::PipelineHandle& StrokeRenderer::paintingPipeline(const Slot& slot, bool live) {
    const bool straight = slot.kind == QuadKind::StraightStroke;
    if (!live) return straight ? (slot.textured ? texturedStraightPipeline_ : straightPipeline_) : subcurvePipeline_;
    prepareLiveColours();
    return straight ? (slot.textured ? liveTexturedStraightPipeline_ : liveStraightPipeline_) : liveSubcurvePipeline_;
}

void StrokeRenderer::uploadQuadIndices() {
    // Two triangles a quad over its corners 0-3 (quad_corner.glsl), in the order a triangle strip over
    // them makes, (0, 1, 2) and (1, 3, 2), so that they rasterize as the strip would.
    constexpr uint16_t kCorners[6] = {0, 1, 2, 1, 3, 2};
    const VkDeviceSize bytes = VkDeviceSize(kQuadsPerInstance) * 6 * sizeof(uint16_t);
    gpu::Buffer staging(ctx_, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, gpu::MemoryUse::Upload, "quad index staging");
    uint16_t* index = staging.as<uint16_t>();
    for (uint32_t q = 0; q < uint32_t(kQuadsPerInstance); ++q)
        for (int k = 0; k < 6; ++k) index[6 * q + k] = uint16_t(4 * q + kCorners[k]);
    quadIndices_ = gpu::Buffer(ctx_, bytes, VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT,
                               gpu::MemoryUse::Device, "quad indices");
    gpu::CommandRecorder rec(ctx_);
    VkCommandBuffer cmd = rec.begin();
    const VkBufferCopy region{0, 0, bytes};
    ctx_.vk().CmdCopyBuffer(cmd, staging.handle(), quadIndices_.handle(), 1, &region);
    gpu::pipelineBarrier(ctx_, cmd,
                         {gpu::memoryBarrier(VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                             VK_PIPELINE_STAGE_2_INDEX_INPUT_BIT, VK_ACCESS_2_INDEX_READ_BIT)});
    rec.submitAndWait("uploading quad indices");
}

void StrokeRenderer::uploadBrushes(const BrushAtlas& brushes) {
    const std::vector<uint8_t> texels = bakeBrushLayers(brushes);
    const uint32_t layers = uint32_t(brushes.count * kReliefLevels + (brushes.colours.empty() ? 0 : brushes.count));
    colourBrushes_ = !brushes.colours.empty();
    brushCount_ = brushes.count;
    if (layers > ctx_.properties().limits.maxImageArrayLayers)
        throw Error("brush atlas: " + std::to_string(brushes.count) + " brushes need " + std::to_string(layers) +
                    " texture layers, the device has " + std::to_string(ctx_.properties().limits.maxImageArrayLayers) +
                    " (use fewer brushes, brushCount)");
    brushAtlas_ = gpu::Image(ctx_, uint32_t(brushes.width), uint32_t(brushes.height), layers, VK_FORMAT_R8G8B8A8_UNORM,
                             VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT, "brush atlas");
    gpu::Buffer staging(ctx_, texels.size(), VK_BUFFER_USAGE_TRANSFER_SRC_BIT, gpu::MemoryUse::Upload, "brush staging");
    std::memcpy(staging.as<uint8_t>(), texels.data(), texels.size());
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, layers};
    region.imageExtent = {brushAtlas_.width(), brushAtlas_.height(), 1};

    gpu::CommandRecorder rec(ctx_);
    VkCommandBuffer cmd = rec.begin();
    using namespace gpu;
    pipelineBarrier(ctx_, cmd, {},
                    {imageBarrier(brushAtlas_.handle(), VK_PIPELINE_STAGE_2_NONE, VK_ACCESS_2_NONE,
                                  VK_IMAGE_LAYOUT_UNDEFINED, VK_PIPELINE_STAGE_2_COPY_BIT,
                                  VK_ACCESS_2_TRANSFER_WRITE_BIT, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, layers)});
    ctx_.vk().CmdCopyBufferToImage(cmd, staging.handle(), brushAtlas_.handle(), VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1,
                           &region);
    pipelineBarrier(ctx_, cmd, {},
                    {imageBarrier(brushAtlas_.handle(), VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                  VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT,
                                  VK_ACCESS_2_SHADER_SAMPLED_READ_BIT, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, layers)});
    rec.submitAndWait("uploading brushes");
}

void StrokeRenderer::createLayouts() {
    VkDevice d = ctx_.device();
    VkDescriptorSetLayoutBinding bindings[4] = {
        {0, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr},
        {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT, nullptr},
        {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr},
        {3, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_VERTEX_BIT, nullptr}};
    VkDescriptorSetLayoutCreateInfo setInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    setInfo.bindingCount = 4;
    setInfo.pBindings = bindings;
    gpu::check(ctx_.vk().CreateDescriptorSetLayout(d, &setInfo, nullptr, setLayout_.out()), "creating the stroke descriptor layout");

    VkPushConstantRange range{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(StrokePush)};
    VkPipelineLayoutCreateInfo layoutInfo{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    layoutInfo.setLayoutCount = 1;
    layoutInfo.pSetLayouts = setLayout_.address();
    layoutInfo.pushConstantRangeCount = 1;
    layoutInfo.pPushConstantRanges = &range;
    gpu::check(ctx_.vk().CreatePipelineLayout(d, &layoutInfo, nullptr, layout_.out()), "creating the stroke pipeline layout");

    const uint32_t n = uint32_t(slots_.size());
    VkDescriptorPoolSize sizes[2] = {{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 2 * n},
                                     {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 2 * n}};
    VkDescriptorPoolCreateInfo poolInfo{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    poolInfo.maxSets = n;
    poolInfo.poolSizeCount = 2;
    poolInfo.pPoolSizes = sizes;
    gpu::check(ctx_.vk().CreateDescriptorPool(d, &poolInfo, nullptr, pool_.out()), "creating the stroke descriptor pool");
    for (Slot& slot : slots_) {
        VkDescriptorSetAllocateInfo alloc{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
        alloc.descriptorPool = pool_.get();
        alloc.descriptorSetCount = 1;
        alloc.pSetLayouts = setLayout_.address();
        gpu::check(ctx_.vk().AllocateDescriptorSets(d, &alloc, &slot.set), "allocating a stroke descriptor set");
    }
}

gpu::PipelineHandle StrokeRenderer::createPipeline(const char* vertex, const char* fragment, Depth depth, bool textured,
                                                   bool live) {
    VkDevice d = ctx_.device();
    const gpu::ShaderModuleHandle vertModule = gpu::createShaderModule(ctx_, vertex);
    const gpu::ShaderModuleHandle fragModule =
        fragment ? gpu::createShaderModule(ctx_, fragment) : gpu::ShaderModuleHandle();
    const VkShaderModule vert = vertModule.get(), frag = fragModule.get();
    // stroke.frag's kWholeShininess (constant 0): a whole shininess in [0, 63] is raised by squaring
    // rather than pow(). Fragment shaders without the constant ignore it.
    // straight_stroke.frag's kTextured (constant 1): which brush its strokes have.
    // kWide (constant 2, stroke_interface.glsl, both stages): the wide canvas and colours.
    const float shininess = light_.shininess;
    // straight_stroke.frag's kColourBrushes (constant 2): the atlas has colour textures (brush_layers.hpp).
    // stroke.frag's kBrushCount (constant 3): where the colour textures start.
    // kLiveColour (constant 5, live_colour.glsl, the vertex shaders): colours sampled from the frame.
    struct {
        int32_t wholeShininess;
        VkBool32 textured;
        VkBool32 colourBrushes;
        int32_t brushCount;
        VkBool32 wide;
        VkBool32 live;
    } constants{shininess >= 0.f && shininess <= 63.f && shininess == std::floor(shininess) ? int32_t(shininess) : -1,
                textured ? VK_TRUE : VK_FALSE, colourBrushes_ ? VK_TRUE : VK_FALSE, brushCount_,
                wide_ ? VK_TRUE : VK_FALSE, live ? VK_TRUE : VK_FALSE};
    const VkSpecializationMapEntry entries[6] = {
        {0, offsetof(decltype(constants), wholeShininess), sizeof(int32_t)},
        {1, offsetof(decltype(constants), textured), sizeof(VkBool32)},
        {2, offsetof(decltype(constants), colourBrushes), sizeof(VkBool32)},
        {3, offsetof(decltype(constants), brushCount), sizeof(int32_t)},
        {4, offsetof(decltype(constants), wide), sizeof(VkBool32)},
        {5, offsetof(decltype(constants), live), sizeof(VkBool32)}};
    const VkSpecializationInfo specialization{6, entries, sizeof(constants), &constants};
    VkPipelineShaderStageCreateInfo stages[2] = {
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_VERTEX_BIT, vert, "main",
         &specialization},
        {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_FRAGMENT_BIT, frag, "main",
         &specialization}};

    VkPipelineVertexInputStateCreateInfo vertexInput{VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    VkPipelineInputAssemblyStateCreateInfo assembly{VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO};
    assembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
    VkPipelineViewportStateCreateInfo viewport{VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO};
    viewport.viewportCount = 1;
    viewport.scissorCount = 1;
    VkPipelineRasterizationStateCreateInfo raster{VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO};
    raster.polygonMode = VK_POLYGON_MODE_FILL;
    raster.cullMode = VK_CULL_MODE_NONE;
    raster.lineWidth = 1.f;
    VkPipelineMultisampleStateCreateInfo multisample{VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO};
    multisample.rasterizationSamples = VK_SAMPLE_COUNT_1_BIT;
    VkPipelineColorBlendAttachmentState blend{};
    blend.blendEnable = VK_TRUE;
    blend.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    blend.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    blend.colorBlendOp = VK_BLEND_OP_ADD;
    blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    blend.alphaBlendOp = VK_BLEND_OP_ADD;
    blend.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_G_BIT | VK_COLOR_COMPONENT_B_BIT |
                           VK_COLOR_COMPONENT_A_BIT;
    VkPipelineColorBlendStateCreateInfo blending{VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO};
    blending.attachmentCount = 1;
    blending.pAttachments = &blend;
    VkDynamicState dynamicStates[2] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
    VkPipelineDynamicStateCreateInfo dynamic{VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO};
    dynamic.dynamicStateCount = 2;
    dynamic.pDynamicStates = dynamicStates;
    VkFormat format = targetFormat_;
    VkPipelineRenderingCreateInfo rendering{VK_STRUCTURE_TYPE_PIPELINE_RENDERING_CREATE_INFO};
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachmentFormats = &format;

    // The core pass writes only depth (no fragment shader: nothing to shade); the painting keeps to
    // the fragments at or in front of the nearest core, and leaves the depth as it is.
    VkPipelineDepthStencilStateCreateInfo depthState{VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO};
    depthState.depthTestEnable = depth != Depth::None;
    depthState.depthWriteEnable = depth == Depth::WriteCores;
    depthState.depthCompareOp = depth == Depth::WriteCores ? VK_COMPARE_OP_LESS : VK_COMPARE_OP_LESS_OR_EQUAL;
    if (depth == Depth::WriteCores) {
        blend.blendEnable = VK_FALSE;
        blend.colorWriteMask = 0;
    }
    if (depth != Depth::None) rendering.depthAttachmentFormat = kDepthFormat;

    VkGraphicsPipelineCreateInfo info{VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO, &rendering};
    info.stageCount = frag ? 2 : 1;
    info.pDepthStencilState = &depthState;
    info.pStages = stages;
    info.pVertexInputState = &vertexInput;
    info.pInputAssemblyState = &assembly;
    info.pViewportState = &viewport;
    info.pRasterizationState = &raster;
    info.pMultisampleState = &multisample;
    info.pColorBlendState = &blending;
    info.pDynamicState = &dynamic;
    info.layout = layout_.get();
    gpu::PipelineHandle pipeline(ctx_);
    VkResult r = ctx_.vk().CreateGraphicsPipelines(d, VK_NULL_HANDLE, 1, &info, nullptr, pipeline.out());
    gpu::check(r, (std::string("creating the stroke pipeline ") + vertex).c_str());
    ctx_.setName(VK_OBJECT_TYPE_PIPELINE, uint64_t(pipeline.get()), vertex);
    return pipeline;
}


void StrokeRenderer::setQuads(const QuadBatch& batch, uint32_t slotIndex) {
    Slot& slot = slots_.at(slotIndex);
    if (batch.wide != wide_ || (wide_ && batch.wideColours.size() != batch.quads.size()))
        throw Error(wide_ ? "internal error: a wide canvas is painted from quads with full-depth colours"
                          : "internal error: full-depth colours need a wide canvas");
    VkDeviceSize bytes = std::max<VkDeviceSize>(sizeof(QuadInstance), batch.quads.size() * sizeof(QuadInstance));
    if (!slot.instances || slot.instances.size() < bytes) {
        // Grow by half again, so a slowly rising stroke count does not reallocate every frame.
        slot.instances = gpu::Buffer(ctx_, bytes + bytes / 2, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT,
                                     gpu::MemoryUse::Upload, "quad instances");
        constexpr VkDeviceSize kColourBytes = sizeof(glm::vec4);
        static_assert(sizeof(QuadInstance) % kColourBytes == 0);
        if (wide_)
            slot.wideColours = gpu::Buffer(ctx_, slot.instances.size() / (sizeof(QuadInstance) / kColourBytes),
                                           VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, gpu::MemoryUse::Upload,
                                           "quad wide colours");
        VkDescriptorBufferInfo bufferInfo{slot.instances.handle(), 0, VK_WHOLE_SIZE};
        // Without a wide canvas the shaders never read binding 3, but it must name a buffer: the instances.
        VkDescriptorBufferInfo wideInfo{wide_ ? slot.wideColours.handle() : slot.instances.handle(), 0, VK_WHOLE_SIZE};
        VkDescriptorImageInfo brushInfo{sampler_.get(), brushAtlas_.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        VkDescriptorImageInfo frameInfo{sampler_.get(), frameImage_.view(), VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
        VkWriteDescriptorSet writes[4];
        for (uint32_t i = 0; i < 4; ++i) {
            writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
            writes[i].dstSet = slot.set;
            writes[i].dstBinding = i;
            writes[i].descriptorCount = 1;
            writes[i].descriptorType = i == 0 || i == 3 ? VK_DESCRIPTOR_TYPE_STORAGE_BUFFER
                                                        : VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        }
        writes[0].pBufferInfo = &bufferInfo;
        writes[1].pImageInfo = &brushInfo;
        writes[2].pImageInfo = &frameInfo;
        writes[3].pBufferInfo = &wideInfo;
        ctx_.vk().UpdateDescriptorSets(ctx_.device(), 4, writes, 0, nullptr);
    }
    if (!batch.quads.empty())
        std::memcpy(slot.instances.mapped(), batch.quads.data(), batch.quads.size() * sizeof(QuadInstance));
    if (wide_ && !batch.wideColours.empty())
        std::memcpy(slot.wideColours.mapped(), batch.wideColours.data(), batch.wideColours.size() * sizeof(glm::vec4));
    slot.kind = batch.kind;
    // One pipeline draws all of a batch's straight strokes, so they must share their kind of brush.
    const auto textured = [](const QuadInstance& q) { return q.brush != kAntialiasedBrush; };
    slot.textured = !batch.quads.empty() && textured(batch.quads.front());
    if (batch.kind == QuadKind::StraightStroke &&
        std::any_of(batch.quads.begin(), batch.quads.end(), [&](const QuadInstance& q) { return textured(q) != slot.textured; }))
        throw Error("internal error: a batch of straight strokes mixes antialiased and textured brushes");
    slot.layerStart = batch.layerStart;
}

void StrokeRenderer::record(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas, uint32_t slot,
                            bool liveColour) {
    drawLayers(cmd, timer, canvas, slot, Draw::Painting, liveColour);
}

void StrokeRenderer::recordRange(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas, uint32_t first,
                                 uint32_t end, uint32_t slot) {
    if (first > 0 && targetLayout_ == VK_IMAGE_LAYOUT_UNDEFINED)
        throw Error("internal error: quads drawn onto a canvas that was never painted");
    drawLayers(cmd, timer, canvas, slot, Draw::Painting, false, first, end, first > 0);
}

void StrokeRenderer::drawLayers(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas, uint32_t slotIndex,
                                Draw draw, bool liveColour, uint32_t first, uint32_t end, bool load) {
    using namespace gpu;
    const Slot& slot = slots_.at(slotIndex);
    if (!slot.instances) throw Error("internal error: a stroke pass was recorded before its quads were set");
    // The previous frame's copy or blit must finish reading the canvas, and a previous raw draw (which
    // has no copy) finish writing it, before this frame clears it. A canvas drawn onto keeps its
    // contents: it leaves the layout the last command put it in.
    pipelineBarrier(ctx_, cmd, {},
                    {imageBarrier(target_.handle(),
                                  VK_PIPELINE_STAGE_2_COPY_BIT | VK_PIPELINE_STAGE_2_BLIT_BIT |
                                      VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                                  load ? targetLayout_ : VK_IMAGE_LAYOUT_UNDEFINED,
                                  VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_2_COLOR_ATTACHMENT_READ_BIT,
                                  VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL)});
    targetLayout_ = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    // Host writes to the instance buffer happen before the submission, which makes them visible.
    VkRenderingAttachmentInfo attachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    attachment.imageView = target_.view();
    attachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    attachment.loadOp = load ? VK_ATTACHMENT_LOAD_OP_LOAD : VK_ATTACHMENT_LOAD_OP_CLEAR;
    attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
    attachment.clearValue.color = {{canvas.r, canvas.g, canvas.b, 1.f}};
    VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
    rendering.renderArea = {{0, 0}, {width_, height_}};
    rendering.layerCount = 1;
    rendering.colorAttachmentCount = 1;
    rendering.pColorAttachments = &attachment;
    bool straight = slot.kind == QuadKind::StraightStroke;
    // Curly strokes paint behind their opaque cores (stroke_core.vert): the depth is cleared to the
    // farthest each frame, after the last frame's tests are done with it. Not the impressionist
    // strokes: their cores are a few pixels each, and a pass over 200k of them costs more than it
    // saves.
    const bool cores = draw != Draw::Raw && !straight && corePipeline_.get() != VK_NULL_HANDLE;
    VkRenderingAttachmentInfo depthAttachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
    if (cores) {
        constexpr VkPipelineStageFlags2 tests =
            VK_PIPELINE_STAGE_2_EARLY_FRAGMENT_TESTS_BIT | VK_PIPELINE_STAGE_2_LATE_FRAGMENT_TESTS_BIT;
        constexpr VkAccessFlags2 access =
            VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT;
        pipelineBarrier(ctx_, cmd, {},
                        {imageBarrier(depth_.handle(), tests, VK_ACCESS_2_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
                                      VK_IMAGE_LAYOUT_UNDEFINED, tests, access,
                                      VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL, 1, VK_IMAGE_ASPECT_DEPTH_BIT)});
        depthAttachment.imageView = depth_.view();
        depthAttachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL;
        depthAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
        depthAttachment.storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
        depthAttachment.clearValue.depthStencil = {1.f, 0};
        rendering.pDepthAttachment = &depthAttachment;
    }

    glm::vec3 l = glm::normalize(light_.direction);
    glm::vec3 h = glm::normalize(l + glm::vec3(0.f, 0.f, 1.f));
    StrokePush push{{l.x, l.y, l.z, light_.bumpStrength},
                    {light_.diffuse, light_.specular, light_.shininess, 0.f},
                    {h.x, h.y, h.z, std::pow(h.z, light_.shininess)},
                    {float(width_), float(height_)}};
    const gpu::PipelineHandle& chosen =
        draw == Draw::Raw        ? (straight ? rawStraightPipeline_ : rawSubcurvePipeline_)
        : draw == Draw::MaskOnly ? maskSubcurvePipeline_
                                 : paintingPipeline(slot, liveColour);
    const VkPipeline pipeline = chosen.get();
    const char* pass = draw == Draw::Raw ? "raw_draw" : draw == Draw::MaskOnly ? "mask_draw" : "painting";
    uint32_t query = kDraws * slotIndex + uint32_t(draw);
    {
        TimedPass t(ctx_, timer, cmd, pass);
        queries_.reset(cmd, query);
        ctx_.fn().cmdBeginRendering(cmd, &rendering);
        VkViewport vp{0.f, 0.f, float(width_), float(height_), 0.f, 1.f};
        VkRect2D scissor{{0, 0}, {width_, height_}};
        ctx_.vk().CmdSetViewport(cmd, 0, 1, &vp);
        ctx_.vk().CmdSetScissor(cmd, 0, 1, &scissor);
        ctx_.vk().CmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
        ctx_.vk().CmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout_.get(), 0, 1, &slot.set, 0, nullptr);
        ctx_.vk().CmdPushConstants(cmd, layout_.get(), VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push),
                           &push);
        // The quads [from, from + count): whole instances of kQuadsPerInstance, then one of the rest;
        // the vertex offset makes the indices' corners those of the draw's first quad.
        ctx_.vk().CmdBindIndexBuffer(cmd, quadIndices_.handle(), 0, VK_INDEX_TYPE_UINT16);
        const auto drawQuads = [&](uint32_t from, uint32_t count) {
            const uint32_t perInstance = uint32_t(kQuadsPerInstance), whole = count / perInstance;
            const uint32_t rest = count - whole * perInstance;
            if (whole > 0) ctx_.vk().CmdDrawIndexed(cmd, 6 * perInstance, whole, 0, int32_t(4 * from), 0);
            if (rest > 0) ctx_.vk().CmdDrawIndexed(cmd, 6 * rest, 1, 0, int32_t(4 * (from + whole * perInstance)), 0);
        };
        const uint32_t quads = slot.layerStart.empty() ? 0 : slot.layerStart.back();
        end = std::min(end, quads);
        first = std::min(first, end);
        if (cores && end > first) {
            // Every layer's cores at once: depth keeps the latest at each pixel whatever the order.
            DebugLabel label(ctx_, cmd, "opaque_cores");
            ctx_.vk().CmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, corePipeline_.get());
            drawQuads(first, end - first);
            ctx_.vk().CmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
        }
        // The fragment count: the layers' draws, not the cores' (lavapipe counts those too, with no
        // fragment shader to run), so painting and raw draw compare.
        queries_.begin(cmd, query);
        // The layers one after another, coarse to fine, so finer strokes land on top.
        for (size_t layer = 0; layer + 1 < slot.layerStart.size(); ++layer) {
            const uint32_t from = std::max(first, slot.layerStart[layer]);
            const uint32_t to = std::min(end, slot.layerStart[layer + 1]);
            if (to <= from) continue;
            const uint32_t count = to - from;
            std::string name = (draw == Draw::Painting ? "paint_layer" : draw == Draw::Raw ? "raw_layer" : "mask_layer") +
                               std::to_string(layer);
            DebugLabel label(ctx_, cmd, name.c_str());
            drawQuads(from, count);
        }
        queries_.end(cmd, query);
        ctx_.fn().cmdEndRendering(cmd);
    }
}

void StrokeRenderer::recordTargetForReading(VkCommandBuffer cmd, VkPipelineStageFlags2 stage) {
    using namespace gpu;
    pipelineBarrier(ctx_, cmd, {},
                    {imageBarrier(target_.handle(), VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                  VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, stage,
                                  VK_ACCESS_2_TRANSFER_READ_BIT, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)});
    targetLayout_ = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
}

void StrokeRenderer::recordReadback(VkCommandBuffer cmd, gpu::GpuTimer& timer) {
    using namespace gpu;
    if (!readback_) throw Error("internal error: a host engine's painting is blitted out, not read back");
    TimedPass t(ctx_, timer, cmd, "readback");
    recordTargetForReading(cmd, VK_PIPELINE_STAGE_2_COPY_BIT);
    VkBufferImageCopy region{};
    region.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    region.imageExtent = {width_, height_, 1};
    ctx_.vk().CmdCopyImageToBuffer(cmd, target_.handle(), VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, readback_.handle(), 1,
                           &region);
    pipelineBarrier(ctx_, cmd,
                    {memoryBarrier(VK_PIPELINE_STAGE_2_COPY_BIT, VK_ACCESS_2_TRANSFER_WRITE_BIT,
                                   VK_PIPELINE_STAGE_2_HOST_BIT, VK_ACCESS_2_HOST_READ_BIT)});
}

void StrokeRenderer::recordBlitTo(VkCommandBuffer cmd, gpu::GpuTimer& timer, const ImageRef& output,
                                  VkImageLayout finalLayout) {
    using namespace gpu;
    TimedPass t(ctx_, timer, cmd, "output");
    recordTargetForReading(cmd, VK_PIPELINE_STAGE_2_BLIT_BIT);
    blitToHostImage(ctx_, cmd, target_.handle(), {width_, height_}, output, finalLayout);
}

cv::Mat StrokeRenderer::readback() const {
    if (wide_) {
        const cv::Mat half(int(height_), int(width_), CV_16FC4, readback_.mapped());
        cv::Mat out;
        half.convertTo(out, CV_32F);
        return out;
    }
    cv::Mat out(int(height_), int(width_), CV_8UC4);
    std::memcpy(out.data, readback_.mapped(), size_t(width_) * height_ * 4);
    return out;
}

}  // namespace impasto
