// The diagnostic draws of StrokeRenderer: the painting's quads again with another fragment shader, for
// the benchmark's split of what a painting costs (geometry, one texture fetch, relief and light).
#include "paint/stroke_renderer.hpp"

#include "base/error.hpp"

namespace impasto {

void StrokeRenderer::createDiagnosticPipelines() {
    if (rawSubcurvePipeline_.get() != VK_NULL_HANDLE) return;
    // The same vertex shaders (so the same geometry) and the same blend state as the painting.
    rawSubcurvePipeline_ = createPipeline("stroke.vert", "flat.frag");
    rawStraightPipeline_ = createPipeline("straight_stroke.vert", "flat_straight.frag");
    // The mask-only draw paints behind the same opaque cores as the painting, so the two differ only in
    // their fragment shader: their ratio is what the relief and the light cost.
    maskSubcurvePipeline_ = createPipeline("stroke.vert", "mask.frag",
                                           corePipeline_.get() != VK_NULL_HANDLE ? Depth::TestCores : Depth::None);
}

void StrokeRenderer::recordRaw(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas, bool readBack,
                               uint32_t slot) {
    createDiagnosticPipelines();
    drawLayers(cmd, timer, canvas, slot, Draw::Raw, false);
    if (readBack) recordReadback(cmd, timer);
}

void StrokeRenderer::recordDiagnostic(VkCommandBuffer cmd, gpu::GpuTimer& timer, glm::vec3 canvas, DiagnosticDraw draw,
                                      uint32_t slot) {
    if (draw == DiagnosticDraw::MaskOnly && slots_.at(slot).kind == QuadKind::StraightStroke)
        throw Error("internal error: the mask-only draw is for curly quads; straight strokes have no brush to fetch");
    createDiagnosticPipelines();
    drawLayers(cmd, timer, canvas, slot, draw == DiagnosticDraw::Raw ? Draw::Raw : Draw::MaskOnly, false);
}

}  // namespace impasto
