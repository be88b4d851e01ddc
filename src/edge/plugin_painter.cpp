#include "edge/plugin_painter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "config/config.hpp"
#include "edge/environment.hpp"

namespace impasto {

double sliderFactor(double slider) { return std::pow(4.0, 2.0 * std::clamp(slider, 0.0, 1.0) - 1.0); }

PaintParams paramsForLook(const PluginLook& look) {
    if (!(look.strokeSize > 0.0) || !(look.detail > 0.0))
        throw UsageError("stroke size and detail must be > 0");
    // The config reader checks the style's and the preset's names; a style's own preset is "default"
    // with that style, as it is for PostProcess.
    const nlohmann::json j{{"preset", look.preset.empty() ? "default" : look.preset},
                           {"style", look.style},
                           {"seed", look.seed},
                           {"canvas", toHexColour(look.canvas)}};
    PaintParams p = paramsFromJson(j, defaultParams());
    p.coherence.enabled = look.coherence;
    const float size = float(look.strokeSize), detail = float(look.detail);
    for (LayerParams& l : p.curly.layers) {
        l.cellPx *= size;
        l.widthPx *= size;
        l.stepPx *= size;
    }
    p.curly.adaptiveMaxLengthPx *= size;
    p.curly.field.detailMiddle /= detail;
    p.curly.field.detailHigh /= detail;
    ImpressionistParams& ip = p.impressionist;
    const float spacing = size / detail;
    ip.radiusMin *= size;
    ip.radiusMax *= size;
    ip.lengthMin *= size;
    ip.lengthMax *= size;
    ip.spacingPx *= spacing;
    ip.coverRadiusPx *= spacing;
    ip.maxTriangleAreaPx2 *= spacing * spacing;
    ip.closenessPx *= spacing;
    return paramsFromJson(toJson(p), p);  // the scaled values checked as a config file's would be
}

PluginPainter::PluginPainter(uint32_t width, uint32_t height, const PluginLook& look)
    : width_(width), height_(height), ctx_(contextOptionsFromEnvironment("")), params_(paramsForLook(look)) {
    if (width == 0 || height == 0) throw UsageError("the frame size is empty");
    const uint32_t limit = ctx_.properties().limits.maxImageDimension2D;
    if (width > limit || height > limit)
        throw Error(std::to_string(width) + "x" + std::to_string(height) + " frames are beyond the device's " +
                    std::to_string(limit));
}

void PluginPainter::setLook(const PluginLook& look) {
    params_ = paramsForLook(look);
    painter_.reset();
    restart_ = true;
}

std::string PluginPainter::deviceDescription() const { return ctx_.deviceName() + " (" + ctx_.driverDescription() + ")"; }

bool PluginPainter::followsLastFrame(double seconds) {
    if (restart_) return false;
    if (seconds == lastSeconds_) return true;
    const double step = seconds - lastSeconds_;
    if (!(step > 0.0)) return false;
    if (stepSeconds_ > 0.0 && step > 3.0 * stepSeconds_) return false;
    stepSeconds_ = stepSeconds_ > 0.0 ? 0.9 * stepSeconds_ + 0.1 * step : step;
    return true;
}

bool PluginPainter::paint(const uint8_t* in, size_t inStride, double seconds, uint8_t* out, size_t outStride) {
    const cv::Mat rgba(int(height_), int(width_), CV_8UC4, const_cast<uint8_t*>(in), inStride);
    cv::Mat target(int(height_), int(width_), CV_8UC4, out, outStride);
    try {
        if (!followsLastFrame(seconds)) {
            // A new painter, not a reset one: the painting from here is the one a fresh start at this
            // frame makes (stroke ids, and the brushes they pick, count from the start again).
            painter_.reset();
            stepSeconds_ = 0.0;
        }
        restart_ = false;
        lastSeconds_ = seconds;
        if (!painter_) painter_ = std::make_unique<FramePainter>(ctx_, width_, height_, params_);
        cv::cvtColor(rgba, rgb_, cv::COLOR_RGBA2RGB);
        const FrameResult r = painter_->paint(rgb_);
        // The painting's colour, the frame's own alpha, straight into the host's buffer.
        const int colour[] = {0, 0, 1, 1, 2, 2}, alpha[] = {3, 3};
        cv::mixChannels(&r.painting, 1, &target, 1, colour, 3);
        if (in != out) cv::mixChannels(&rgba, 1, &target, 1, alpha, 1);
        ++painted_;
        return true;
    } catch (const std::exception& e) {
        if (in != out) rgba.copyTo(target);
        // A painter that failed half-way is made again for the next frame.
        painter_.reset();
        restart_ = true;
        if (lastError_ != e.what()) std::fprintf(stderr, "impasto: %s; the frame passes through unpainted\n", e.what());
        lastError_ = e.what();
        return false;
    }
}

}  // namespace impasto
