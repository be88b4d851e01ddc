// The stroke graphics pass: one instanced draw of quads per layer, coarse to fine, into an RGBA8
// canvas, then a copy of the canvas for readback. Curly strokes come as subcurve quads with the
// bump-mapped brush atlas; impressionist strokes as one quad per straight stroke.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <vulkan/vulkan.h>

#include "gpu/compute_pipeline.hpp"
#include "gpu/context.hpp"
#include "gpu/resources.hpp"
#include "gpu/timestamps.hpp"
#include "impasto/params.hpp"
#include "paint/brushes.hpp"
#include "paint/stroke_quads.hpp"

namespace impasto {

class StrokeRenderer {
public:
    StrokeRenderer(const gpu::Context& ctx, uint32_t width, uint32_t height, const BrushAtlas& brushes,
                   const LightParams& light);
    ~StrokeRenderer();
    StrokeRenderer(const StrokeRenderer&) = delete;
    StrokeRenderer& operator=(const StrokeRenderer&) = delete;

    // Copies the quads into the instance buffer (grown when needed, never shrunk).
    void setQuads(const QuadBatch& batch);
    // Clears to the canvas colour, draws every layer, copies the result to the readback buffer.
    void record(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas);
    // After the submission's fence: the painting, CV_8UC4 RGBA.
    cv::Mat readback() const;

private:
    void createLayouts();
    VkPipeline createPipeline(const char* vertex, const char* fragment);
    void uploadBrushes(const BrushAtlas& brushes);

    const gpu::Context& ctx_;
    uint32_t width_, height_;
    LightParams light_;
    gpu::Image target_, brushAtlas_;
    gpu::Buffer readback_, instances_;
    QuadBatch batch_;
    VkSampler sampler_ = VK_NULL_HANDLE;
    VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
    VkPipelineLayout layout_ = VK_NULL_HANDLE;
    VkPipeline subcurvePipeline_ = VK_NULL_HANDLE, straightPipeline_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    VkDescriptorSet set_ = VK_NULL_HANDLE;
};

}  // namespace impasto
