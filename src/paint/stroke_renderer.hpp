// The stroke graphics pass: each layer's quads, coarse to fine, drawn as instances of
// kQuadsPerInstance quads (quad_corner.glsl) into an RGBA8 canvas, then the canvas copied out: to a
// readback buffer (own device) or blitted into a host engine's image. Each frame in flight has its own
// quad buffer (the CPU fills the next while the
// GPU may still draw the last). Colours come with the quads (the CPU sampled them) or, "live", are
// sampled on the GPU from the frame image at each stroke's colour point. Curly strokes come as subcurve quads with the
// bump-mapped brush atlas; impressionist strokes as one quad per straight stroke. The same quads
// can also be drawn "raw" with a flat-colour fragment shader: what the driver charges for the
// geometry alone, and a pipeline-statistics query counts the fragments each draw shades. A wide
// renderer paints a half-float canvas from the quads' full-depth colours (QuadBatch::wideColours), for
// frames of more than 8 bits: the same strokes, their colours and highlights above white kept.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <vulkan/vulkan.h>

#include "base/params.hpp"
#include "gpu/compute_pipeline.hpp"
#include "gpu/context.hpp"
#include "gpu/handle.hpp"
#include "gpu/resources.hpp"
#include "gpu/timestamps.hpp"
#include "impasto/image_ref.hpp"
#include "paint/brushes.hpp"
#include "paint/fragment_queries.hpp"
#include "paint/stroke_quads.hpp"

namespace impasto {

// The diagnostic draws: the slot's quads again with another fragment shader. Raw: a flat
// colour (flat.frag), what the driver charges for the geometry alone. MaskOnly, subcurve quads only:
// the brush's alpha mask and the quad's colour, without relief or light (mask.frag), the cheapest
// textured brush.
enum class DiagnosticDraw { Raw, MaskOnly };

class StrokeRenderer {
public:
    // What flat.frag and flat_straight.frag write (opaque magenta), as RGBA8 bytes in the canvas.
    static constexpr uint8_t kRawColour[4] = {255, 0, 255, 255};

    // frameImage: the frame (RGBA8, SHADER_READ_ONLY_OPTIMAL whenever a draw runs) for live colours.
    // opaqueCores: curly strokes paint behind the opaque cores of later ones (stroke_core.vert; where
    // the device has a 32-bit float depth format); false shades every fragment, to the same picture.
    // wide: a kWideTargetFormat canvas, painted from the batches' wideColours (which every batch must
    // then carry), read back as CV_32FC4; otherwise RGBA8, as the quads' packed colours give it.
    StrokeRenderer(const gpu::Context& ctx, uint32_t width, uint32_t height, const BrushAtlas& brushes,
                   const LightParams& light, const gpu::Image& frameImage, uint32_t slots = 1,
                   bool opaqueCores = true, bool wide = false);
    static constexpr VkFormat kWideTargetFormat = VK_FORMAT_R16G16B16A16_SFLOAT;
    StrokeRenderer(const StrokeRenderer&) = delete;
    StrokeRenderer& operator=(const StrokeRenderer&) = delete;

    // Copies the quads into the slot's instance buffer (grown when needed, never shrunk).
    void setQuads(const QuadBatch& batch, uint32_t slot = 0);
    // Makes the pipelines that draw with live colours, which are otherwise made at the first live
    // record(): a host that paints that way calls it up front, so that no frame waits for a compile.
    void prepareLiveColours();
    // Clears to the canvas colour and draws every layer of the slot's quads; liveColour: colours from
    // the frame image instead of the quads'.
    void record(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas, uint32_t slot = 0,
                bool liveColour = false);
    // Draws the slot's quads [first, end) in painting order onto the canvas as the last record(),
    // recordRange() or readback left it (first == 0: onto a cleared canvas), so that a painting grows
    // by its next quads without drawing the earlier ones again. The canvas then equals record() of the
    // quads [0, end): the opaque cores of [first, end) hide only quads of the range (the earlier ones'
    // hidden fragments are already painted over by the opaque paint that hides them).
    void recordRange(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas, uint32_t first, uint32_t end,
                     uint32_t slot = 0);
    // The raw draw: clears to the canvas colour and draws the same quads, layer by layer, with the
    // flat pipeline under the timed pass "raw_draw". No copy to the host unless readBack (tests).
    void recordRaw(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas, bool readBack = false,
                   uint32_t slot = 0);
    // A diagnostic draw under the timed pass "raw_draw" or "mask_draw"; MaskOnly throws for straight
    // strokes, which have no brush texture to fetch.
    void recordDiagnostic(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas, DiagnosticDraw draw,
                          uint32_t slot = 0);
    // Copies the canvas to the readback buffer (timed pass "readback").
    void recordReadback(VkCommandBuffer cmd, gpu::GpuTimer& timer);
    // Blits the canvas into the host's image (scaled to its extent, converted to its format) and leaves
    // that image in finalLayout, its writes available to every later command (timed pass "output").
    void recordBlitTo(VkCommandBuffer cmd, gpu::GpuTimer& timer, const ImageRef& output, VkImageLayout finalLayout);
    // After the submission's fence: the painting, CV_8UC4 RGBA (wide: CV_32FC4 RGBA in 0..1, the colour
    // above 1 where the paint is brighter than white).
    cv::Mat readback() const;
    // After the fence: fragment shader invocations of the last record() / recordRaw() (0 when the
    // device cannot count them). On lavapipe this counts shaded lanes, 16 per touched 4x4 block.
    uint64_t fragmentInvocations(uint32_t slot = 0) const { return queries_.result(kDraws * slot); }
    uint64_t rawFragmentInvocations(uint32_t slot = 0) const { return queries_.result(kDraws * slot + 1); }

private:
    void createLayouts();
    // How a pipeline uses the opaque-core depth: not at all, writing the cores, or painting behind them.
    enum class Depth { None, WriteCores, TestCores };
    // fragment may be null (WriteCores: depth only); textured: straight_stroke.frag's brush; live: the
    // vertex shaders sample the stroke colours from the frame (live_colour.glsl).
    gpu::PipelineHandle createPipeline(const char* vertex, const char* fragment, Depth depth = Depth::None,
                                       bool textured = false, bool live = false);
    // The diagnostic draws' pipelines, made at the first diagnostic draw (diagnostic_draws.cpp): a
    // painter that never draws one never compiles them.
    void createDiagnosticPipelines();
    void uploadBrushes(const BrushAtlas& brushes);
    void uploadQuadIndices();
    // What drawLayers draws: the painting or one of the diagnostic draws (1 + DiagnosticDraw).
    enum class Draw { Painting, Raw, MaskOnly };
    static constexpr uint32_t kDraws = 3;  // fragment queries per slot, one for each Draw
    // Draws the quads [first, end) of the slot; load: onto the canvas as it is, else a cleared one.
    void drawLayers(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas, uint32_t slot, Draw draw,
                    bool liveColour, uint32_t first = 0, uint32_t end = UINT32_MAX, bool load = false);
    void recordTargetForReading(VkCommandBuffer cmd, VkPipelineStageFlags2 stage);

    // What one frame in flight draws.
    struct Slot {
        gpu::Buffer instances;
        gpu::Buffer wideColours;  // a wide renderer's, as many as the instances have room for
        VkDescriptorSet set = VK_NULL_HANDLE;
        QuadKind kind = QuadKind::Subcurve;
        bool textured = false;  // straight strokes with a brush texture, not antialiased lines
        std::vector<uint32_t> layerStart;
    };
    // The pipeline that paints the slot's quads, with live colours or the quads' own.
    const gpu::PipelineHandle& paintingPipeline(const Slot& slot, bool live);

    const gpu::Context& ctx_;
    uint32_t width_, height_;
    bool wide_;
    VkFormat targetFormat_;
    LightParams light_;
    bool colourBrushes_ = false;  // the atlas has colour textures after the relief layers
    int32_t brushCount_ = 1;
    const gpu::Image& frameImage_;
    gpu::Image target_, brushAtlas_;
    // Where the canvas is after the last command recorded on it: a draw (COLOR_ATTACHMENT_OPTIMAL) or
    // a copy or blit out of it (TRANSFER_SRC_OPTIMAL); UNDEFINED before any.
    VkImageLayout targetLayout_ = VK_IMAGE_LAYOUT_UNDEFINED;
    gpu::Image depth_;  // the opaque cores' draw-order depth; none where the device lacks the format
    gpu::Buffer readback_;
    gpu::Buffer quadIndices_;  // the corners of an instance's quads (uploadQuadIndices)
    std::vector<Slot> slots_;
    gpu::SamplerHandle sampler_;
    gpu::DescriptorSetLayoutHandle setLayout_;
    gpu::PipelineLayoutHandle layout_;
    gpu::DescriptorPoolHandle pool_;  // the slots' sets are freed with it
    gpu::PipelineHandle subcurvePipeline_, straightPipeline_, texturedStraightPipeline_;
    gpu::PipelineHandle corePipeline_;  // the curly quads' opaque cores, depth only; none without depth_
    gpu::PipelineHandle rawSubcurvePipeline_, rawStraightPipeline_, maskSubcurvePipeline_;  // diagnostic
    // The painting's pipelines that sample live colours (prepareLiveColours): only a host engine's
    // pipelined mode draws one.
    gpu::PipelineHandle liveSubcurvePipeline_, liveStraightPipeline_, liveTexturedStraightPipeline_;
    FragmentQueries queries_;
};

}  // namespace impasto
