// Frames through the impressionist style (Litwinowicz 1997): blur + Sobel on the GPU for clipping,
// a wider blur whose near-zero gradients the tensor pull-push pyramid fills for orientation (both on
// the host with a CPU driver); dense optical flow (and tracked features for the motion the frame
// shares), Delaunay add/delete and per-stroke shading on the CPU; one quad per stroke on the GPU.
#pragma once

#include <cstdint>
#include <optional>

#include <opencv2/core/mat.hpp>

#include "field/gpu_tensor_field.hpp"
#include "field/host_tensor_field.hpp"
#include "frame/paint_stages.hpp"
#include "paint/hidden_strokes.hpp"
#include "strokes/impressionist_coherence.hpp"
#include "track/dense_flow.hpp"
#include "track/feature_tracker.hpp"

namespace impasto {

class ImpressionistStages : public PaintStages {
public:
    ImpressionistStages(const gpu::Context& ctx, const FrameInput& input, const PaintParams& params, uint32_t slots);

    // The frame's noise, for its near-zero gradient (else the analysis takes the frame before's).
    void preview(const cv::Mat& rgb8) override;
    void recordAnalysis(VkCommandBuffer cmd, gpu::GpuTimer& timer, uint32_t slot) override;
    // The optical flow from the last frame (and the scene-cut test).
    void beginCpu(const cv::Mat& rgb8, FrameResult& result) override;
    // Without the strokes later ones hide, where the CPU leaves them out (hiddenStrokesOn).
    const QuadBatch& finishCpu(const cv::Mat& rgb8, uint32_t slot, FrameResult& result) override;
    const QuadBatch& everyQuad() const override { return batch_; }
    void reset() override;

private:
    bool gpuOrientation() const;
    // The edges and the orientation field on the host (a CPU driver's), read by finishCpu.
    void makeHostFields(const cv::Mat& rgb8, FrameResult& result);
    void measureNoise(const cv::Mat& rgb8);

    uint32_t width_, height_;
    PaintParams params_;
    // The edges for clipping and the orientation field: Vulkan compute passes on a GPU; on a CPU driver,
    // whose shaders run on the same cores as compiled host code but slower, the same passes on the host.
    // One side of each is made.
    std::optional<GpuTensorField> clipField_, orientField_;
    std::optional<HostTensorField> hostClip_, hostOrient_;
    TensorPyramid hostPyramid_;  // hostOrient_'s, made beside the flow
    ImpressionistStrokeSet strokes_;
    FeatureTracker tracker_;  // measures the motion the frame shares (dominantMotion)
    FlowTextureBuffers flowTexture_;
    cv::Mat previousGrey_, lastHistogram_;
    // The noise of the newest frame measured and of the one before (negative: none), which set the
    // near-zero gradient of the orientation field and what the flow can measure.
    double noiseSigma_ = -1.0, previousNoise_ = -1.0;
    bool previewed_ = false;  // grey_ and noiseSigma_ are this frame's already
    cv::Mat noiseResponse_;
    int frameIndex_ = 0;
    bool fresh_ = true;
    QuadBatch batch_;  // every stroke's quad, in the display order
    std::optional<HiddenStrokes> hidden_;
    QuadBatch visible_;  // batch_ without the hidden strokes, where hidden_ finds them
    // The quads of each chunk of strokes (and of the ghosts drawn after them), made apart and joined.
    std::vector<std::vector<QuadInstance>> chunkQuads_;
    std::vector<std::vector<glm::vec4>> chunkWide_;
    // Textured strokes: the atlas brushes they pick from (by id), and for each its RGBA layer + 1 (0: grey).
    std::vector<uint32_t> brushes_;
    std::vector<float> colourLayers_;
    // Fades (impressionist.fadeFrames), as the curly strokes fade: the first id born on each of the last
    // frames, and the strokes deleted lately, still painted at their place in the order while they fade out.
    struct Birth {
        uint32_t firstId;
        int frame;
    };
    struct Ghost {
        ImpressionistStroke stroke;
        glm::vec2 a, b;          // its ends as last drawn, carried by the motion the frame shares
        uint32_t after;          // painted right after this live stroke (kFront: first)
        int left;                // frames of fading still to paint
    };
    static constexpr uint32_t kFront = 0xFFFFFFFFu;
    std::vector<Birth> births_;
    std::vector<Ghost> ghosts_;
    std::vector<RemovedStroke> removed_;  // the strokes this frame took out, for their ghosts
    float fadeIn(uint32_t id) const;
    void updateGhosts();
    std::shared_ptr<std::vector<ImpressionistStroke>> published_;  // FrameResult::impressionist
    // Between beginCpu and finishCpu.
    cv::Mat grey_, flow_, histogram_;
    cv::Matx23f sharedMotion_;  // what the frame's motion shares (a camera's), applied below the flow's noise
    bool carry_ = false, cut_ = false;
};

}  // namespace impasto
