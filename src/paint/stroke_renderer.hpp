// The stroke graphics pass: one instanced draw of quads per layer, coarse to fine, into an RGBA8
// canvas, then a copy of the canvas for readback. Curly strokes come as subcurve quads with the
// bump-mapped brush atlas; impressionist strokes as one quad per straight stroke. The same quads
// can also be drawn "raw" with a flat-colour fragment shader: what the driver charges for the
// geometry alone (issue 5), and a pipeline-statistics query counts the fragments each draw shades.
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

// A pipeline-statistics query pool counting fragment shader invocations, one query per slot; a
// null pool where the device lacks the pipelineStatisticsQuery feature (every count reads 0).
class FragmentQueries {
public:
    FragmentQueries(const gpu::Context& ctx, uint32_t slots);
    ~FragmentQueries();
    FragmentQueries(const FragmentQueries&) = delete;
    FragmentQueries& operator=(const FragmentQueries&) = delete;

    // Both outside a rendering instance: the reset is recorded with the begin, so each submission
    // starts its query from a reset made in its own command buffer.
    void begin(VkCommandBuffer cmd, uint32_t slot);
    void end(VkCommandBuffer cmd, uint32_t slot);
    // After the fence of the submission that recorded the slot; 0 if never recorded or unsupported.
    uint64_t result(uint32_t slot) const;

private:
    const gpu::Context& ctx_;
    VkQueryPool pool_ = VK_NULL_HANDLE;
    std::vector<bool> recorded_;
};

class StrokeRenderer {
public:
    // What flat.frag writes (opaque magenta), as RGBA8 bytes in the canvas.
    static constexpr uint8_t kRawColour[4] = {255, 0, 255, 255};

    StrokeRenderer(const gpu::Context& ctx, uint32_t width, uint32_t height, const BrushAtlas& brushes,
                   const LightParams& light);
    ~StrokeRenderer();
    StrokeRenderer(const StrokeRenderer&) = delete;
    StrokeRenderer& operator=(const StrokeRenderer&) = delete;

    // Copies the quads into the instance buffer (grown when needed, never shrunk).
    void setQuads(const QuadBatch& batch);
    // Clears to the canvas colour, draws every layer, copies the result to the readback buffer.
    void record(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas);
    // The raw draw: clears to the canvas colour and draws the same quads, layer by layer, with the
    // flat pipeline under the timed pass "raw_draw". No copy to the host unless readBack (tests).
    void recordRaw(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas, bool readBack = false);
    // After the submission's fence: the painting, CV_8UC4 RGBA.
    cv::Mat readback() const;
    // After the fence: fragment shader invocations of the last record() / recordRaw() (0 when the
    // device cannot count them). On lavapipe this counts shaded lanes, 16 per touched 4x4 block.
    uint64_t fragmentInvocations() const { return queries_.result(kPaintingQuery); }
    uint64_t rawFragmentInvocations() const { return queries_.result(kRawQuery); }

private:
    void create(const BrushAtlas& brushes);
    void destroyHandles();  // every raw handle below; null ones are skipped by vkDestroy*
    void createLayouts();
    VkPipeline createPipeline(const char* vertex, const char* fragment);
    void uploadBrushes(const BrushAtlas& brushes);
    void drawLayers(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas, bool raw);
    void recordCopy(VkCommandBuffer cmd, gpu::GpuTimer& timer);

    static constexpr uint32_t kPaintingQuery = 0, kRawQuery = 1;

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
    VkPipeline rawSubcurvePipeline_ = VK_NULL_HANDLE, rawStraightPipeline_ = VK_NULL_HANDLE;
    VkDescriptorPool pool_ = VK_NULL_HANDLE;
    VkDescriptorSet set_ = VK_NULL_HANDLE;
    FragmentQueries queries_;
};

}  // namespace impasto
