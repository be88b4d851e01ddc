// What the frei0r filter and the GStreamer element share: a painter for frames that a host program
// hands over one by one with their times, on a device of its own, in the look a person tunes in the
// host's interface; and the rule that an error never takes the host down: the frame passes through
// unpainted and the reason is said once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include <glm/vec3.hpp>
#include <opencv2/core/mat.hpp>

#include "base/params.hpp"
#include "frame/frame_painter.hpp"
#include "gpu/context.hpp"

namespace impasto {

// The handful of parameters a host shows.
struct PluginLook {
    std::string style = "curly";  // curly or impressionist
    std::string preset;           // "" = "default" in the chosen style
    uint64_t seed = 1;
    bool coherence = true;
    double strokeSize = 1.0;  // times the preset's stroke widths, lengths and spacing
    double detail = 1.0;      // above 1: more of the finer strokes (curly) or denser strokes (impressionist)
    glm::vec3 canvas{1.f, 1.f, 1.f};
};

// The parameters of a look, validated as a config file is (UsageError naming the bad value).
PaintParams paramsForLook(const PluginLook& look);

// A host's slider in [0, 1] as a factor in [1/4, 4], 0.5 giving 1.
double sliderFactor(double slider);

class PluginPainter {
public:
    // Its own device: the best GPU, else lavapipe (IMPASTO_* as edge/environment.hpp reads them).
    // Throws Error when there is none, or the look is invalid.
    PluginPainter(uint32_t width, uint32_t height, const PluginLook& look);

    // From the next frame on, which starts a new painting. An invalid look keeps the current one and
    // throws UsageError.
    void setLook(const PluginLook& look);
    // The next frame starts a new painting: the host seeked, flushed or lost frames.
    void restart() { restart_ = true; }

    // Paints the RGBA8 frame `in` (rows of `inStride` bytes) shown at `seconds` into `out`, alpha kept.
    // A time that does not follow the last one (earlier, or more than three frame steps later) starts
    // a new painting, the one a fresh start at this frame makes. The same time again follows it: a host
    // that has no times gives every frame one (Debian 12's ffmpeg 5.1.9 passes its frei0r filters the
    // time of a frame without any), and its frames come in order. On failure the frame passes through,
    // false is returned and lastError() says why (also on stderr, once per distinct reason).
    bool paint(const uint8_t* in, size_t inStride, double seconds, uint8_t* out, size_t outStride);
    const std::string& lastError() const { return lastError_; }
    uint64_t paintedFrames() const { return painted_; }
    std::string deviceDescription() const;

private:
    bool followsLastFrame(double seconds);

    uint32_t width_, height_;
    gpu::Context ctx_;
    PaintParams params_;
    std::unique_ptr<FramePainter> painter_;
    bool restart_ = true;
    double lastSeconds_ = 0.0, stepSeconds_ = 0.0;
    uint64_t painted_ = 0;
    std::string lastError_;
    cv::Mat rgb_;  // the frame without alpha, as the painter takes it; kept from frame to frame
};

}  // namespace impasto
