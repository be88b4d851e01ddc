// The frame being painted, where each part of the pipeline reads it: a packed RGBA8 buffer for the
// compute passes, a sampled RGBA8 image for the stroke pass (colours sampled on the GPU), and the
// pixels on the CPU for tracking and tracing. It comes either from the CPU (own-device mode: the
// CLI, the benchmark, the tests) or from a host engine's image, blitted in: then the CPU's copy is
// read back into one buffer per frame in flight.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <vulkan/vulkan.h>

#include "gpu/context.hpp"
#include "gpu/resources.hpp"
#include "gpu/timestamps.hpp"
#include "impasto/image_ref.hpp"

namespace impasto {

class FrameInput {
public:
    FrameInput(const gpu::Context& ctx, uint32_t width, uint32_t height, uint32_t slots);

    // Own device: keeps the CPU frame (CV_8UC3 RGB of the painting's size) and stages it for recordUpload.
    void upload(const cv::Mat& rgb8);
    // Records the staged frame into the frame buffer and the frame image (timed pass "upload").
    void recordUpload(VkCommandBuffer cmd, gpu::GpuTimer& timer);
    // Host engine: records the host's image blitted (scaled, converted) into the frame image, then copied
    // into the frame buffer and the slot's readback (timed pass "upload"). The input ends in input.layout.
    void recordFromImage(VkCommandBuffer cmd, gpu::GpuTimer& timer, const ImageRef& input, uint32_t slot);

    // The last recorded frame, unpainted, into the host's image (before any painting exists).
    void recordBlitTo(VkCommandBuffer cmd, gpu::GpuTimer& timer, const ImageRef& output, VkImageLayout finalLayout);

    // The frame as the CPU stages see it (CV_8UC3 RGB): the uploaded one, or the slot's readback once
    // the submission that recorded it has finished.
    cv::Mat pixels(uint32_t slot) const;

    const gpu::Buffer& buffer() const { return buffer_; }
    const gpu::Image& image() const { return image_; }  // SHADER_READ_ONLY_OPTIMAL after every record
    uint32_t width() const { return width_; }
    uint32_t height() const { return height_; }

private:
    // The frame image has been written: copy it to the buffers and hand it to the stroke pass.
    void recordImageToBuffers(VkCommandBuffer cmd, const gpu::Buffer* readback);
    // The frame image into TRANSFER_DST, from whatever its last use was.
    void recordImageForWriting(VkCommandBuffer cmd);

    const gpu::Context& ctx_;
    uint32_t width_, height_;
    gpu::Buffer upload_, buffer_;
    gpu::Image image_;
    std::vector<gpu::Buffer> readbacks_;  // host mode, one per frame in flight
    cv::Mat uploaded_;
    bool imageWritten_ = false;  // recorded at least once: its layout is SHADER_READ_ONLY, not UNDEFINED
};

}  // namespace impasto
