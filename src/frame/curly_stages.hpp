// Frames through the curly pipeline (Chen 2011 §3): tensor field on the GPU (on a CPU driver, the
// host), feature tracking, anchor warping and stroke tracing on the CPU; and what carries over from
// one frame to the next.
// Created once per frame size; a still is a video of one frame.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "field/gpu_tensor_field.hpp"
#include "field/host_tensor_field.hpp"
#include "frame/gpu_frame.hpp"
#include "frame/gpu_harris.hpp"
#include "frame/gpu_reference_images.hpp"
#include "frame/paint_stages.hpp"
#include "strokes/curly_evolution.hpp"
#include "track/feature_tracker.hpp"

namespace impasto {

// The tracking of a frame (CV_8UC3 RGB) and what runs beside it on the pool's other thread: the feature
// matches with the frame before (with coherence on), the scene-cut histogram (likewise), with
// prepareReferences the tracer's reference images of `colours` (the frame itself where empty), and
// `beside` where given (the host's tensor field), the first of them to start. Returns when all are
// done, and says when all but `beside` were.
FrameClock::time_point trackFrame(FeatureTracker& tracker, CurlyStrokeSet& strokes, const cv::Mat& rgb8,
                                  const cv::Mat& colours, bool prepareReferences, bool coherent, int minMatches,
                                  FeatureMatches& matches, cv::Mat& histogram, const std::function<void()>& beside = {});

// The host's tensor field of `rgb8` as trackFrame's `beside` task, its time into `ms`.
std::function<void()> hostFieldTask(HostTensorField& field, const cv::Mat& rgb8, double& ms);

class CurlyStages : public PaintStages {
public:
    CurlyStages(const gpu::Context& ctx, const FrameInput& input, const PaintParams& params, uint32_t slots);

    void recordAnalysis(VkCommandBuffer cmd, gpu::GpuTimer& timer, uint32_t slot) override;
    // Tracks the frame's features against the last frame's and, unless the frame is painted from
    // scratch or tracking is lost, moves the strokes' anchors with them: none of it needs the
    // tensor field, so it runs while the GPU computes that.
    void beginCpu(const cv::Mat& rgb8, FrameResult& result) override;
    // The first frame, and every frame with coherence off or after a cut, is painted from scratch;
    // later ones carry the strokes over.
    const QuadBatch& finishCpu(const cv::Mat& rgb8, uint32_t slot, FrameResult& result) override;
    const QuadBatch& everyQuad() const override { return batch_; }
    void reset() override;

private:
    // Who makes a frame's reference images: the tracer itself, the pool's other thread beside the
    // tracking, or the GPU beside the tensor field. Decided here alone (see curly_stages.cpp).
    enum class ReferenceMaker { Tracer, BesideTracking, Gpu };
    ReferenceMaker referenceMaker() const;
    // With the corners' Harris response from the GPU: this frame's corners, from the slot's readback.
    void takeCorners(uint32_t slot, FrameResult& result);

    PaintParams params_;
    // The tensor field, on one side (CurlyParams::fieldOn).
    std::optional<GpuTensorField> gpuField_;
    std::optional<HostTensorField> hostField_;
    FeatureTracker tracker_;
    // The Harris pass, where the tracker takes its corners from the GPU (TrackerParams::harrisOn).
    std::optional<GpuHarris> harris_;
    CurlyStrokeSet strokes_;
    int frameIndex_ = 0;
    bool fresh_ = true;
    bool cpuDevice_ = false;  // a CPU driver (lavapipe)
    std::optional<GpuReferenceImages> gpuReferences_;  // where the device may make the references
    std::vector<bool> referencesRecorded_;  // per slot: its last record made the references on the GPU
    cv::Mat lastTrackedHistogram_;
    QuadBatch batch_;
    // Between beginCpu and finishCpu.
    FeatureMatches matches_;
    cv::Mat histogram_;
    bool restart_ = true, lost_ = false;
};

}  // namespace impasto
