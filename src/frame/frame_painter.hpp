// What the command line, the benchmark and the tests drive: frames in, paintings out, whatever the
// style. A still image is a video of one frame.
#pragma once

#include <cstdint>
#include <memory>

#include <opencv2/core/mat.hpp>

#include "frame/frame_result.hpp"
#include "gpu/context.hpp"
#include "impasto/params.hpp"

namespace impasto {

class FramePainter {
public:
    virtual ~FramePainter() = default;
    // The next frame (CV_8UC3 RGB of the painter's size).
    virtual FrameResult paint(const cv::Mat& rgb8) = 0;
    // The next paint() starts a new painting (as after a scene cut).
    virtual void reset() = 0;
    // The driver's own limit for the last frame (issue 5): its quads drawn again with a flat shader, in GPU
    // ms. Changes nothing the next paint() sees.
    virtual double rawDrawMs() = 0;
};

// The painter of params.style for frames of width x height.
std::unique_ptr<FramePainter> makeFramePainter(const gpu::Context& ctx, uint32_t width, uint32_t height,
                                               const PaintParams& params);

}  // namespace impasto
