// The frei0r filter "impasto" (ffmpeg -vf frei0r=impasto, MLT, Shotcut, Kdenlive, GStreamer's frei0r
// wrapper): frames in order are painted with coherence, a jump in time starts a new painting, and an
// error passes the frame through instead of taking the host down.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <string>

// frei0r.h declares the entry points without a linkage: they are C's.
extern "C" {
#include <frei0r.h>
}

#include "edge/plugin_painter.hpp"

namespace {

using impasto::PluginLook;

struct Instance {
    std::unique_ptr<impasto::PluginPainter> painter;
    PluginLook look, painted;  // as the host set it, and as the painter has it
    // The host reads strings back through pointers into these.
    std::string style, preset;
    uint32_t width = 0;
};

enum Param { kStyle, kPreset, kSeed, kCoherence, kStrokeSize, kDetail, kCanvas, kParamCount };

const f0r_param_info_t kParams[kParamCount] = {
    {"style", F0R_PARAM_STRING, "curly (Chen 2011, long curved strokes) or impressionist (Litwinowicz 1997)"},
    {"preset", F0R_PARAM_STRING,
     "named parameter set: default, fine, bold, paper, impressionist, fat, plate5, plate6 (empty: the style's own)"},
    {"seed", F0R_PARAM_DOUBLE, "the strokes' random seed: 0..1 maps onto 0..1000; a number above 1 is the seed itself"},
    {"coherence", F0R_PARAM_BOOL, "strokes follow the video from frame to frame (off: each frame painted afresh)"},
    {"stroke size", F0R_PARAM_DOUBLE, "0.5 = the preset's strokes; 0 a quarter of their size, 1 four times"},
    {"detail", F0R_PARAM_DOUBLE, "0.5 = the preset's; higher paints more fine strokes (impressionist: denser)"},
    {"canvas", F0R_PARAM_COLOR, "the canvas colour under the strokes"},
};

double sliderOf(double factor) { return 0.5 + std::log(factor) / std::log(4.0) / 2.0; }

bool sameLook(const PluginLook& a, const PluginLook& b) {
    return a.style == b.style && a.preset == b.preset && a.seed == b.seed && a.coherence == b.coherence &&
           a.strokeSize == b.strokeSize && a.detail == b.detail && a.canvas == b.canvas;
}

}  // namespace

extern "C" {

int f0r_init() { return 1; }
void f0r_deinit() {}

void f0r_get_plugin_info(f0r_plugin_info_t* info) {
    info->name = "impasto";
    info->author = "Impasto";
    info->plugin_type = F0R_PLUGIN_TYPE_FILTER;
    info->color_model = F0R_COLOR_MODEL_RGBA8888;
    info->frei0r_version = FREI0R_MAJOR_VERSION;
    info->major_version = 0;
    info->minor_version = 1;
    info->num_params = kParamCount;
    info->explanation = "Paints the video with brush strokes that stay on what they paint from frame to frame";
}

void f0r_get_param_info(f0r_param_info_t* info, int index) {
    if (index >= 0 && index < kParamCount) *info = kParams[index];
}

f0r_instance_t f0r_construct(unsigned int width, unsigned int height) {
    try {
        auto instance = std::make_unique<Instance>();
        instance->painter = std::make_unique<impasto::PluginPainter>(width, height, instance->look);
        instance->painted = instance->look;
        instance->width = width;
        return instance.release();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "impasto: the frei0r filter cannot start: %s\n", e.what());
        return nullptr;
    }
}

void f0r_destruct(f0r_instance_t instance) { delete static_cast<Instance*>(instance); }

void f0r_set_param_value(f0r_instance_t instance, f0r_param_t param, int index) {
    auto* in = static_cast<Instance*>(instance);
    if (!in || !param) return;
    PluginLook& look = in->look;
    switch (index) {
        case kStyle: look.style = *static_cast<f0r_param_string*>(param) ? *static_cast<f0r_param_string*>(param) : ""; break;
        case kPreset: look.preset = *static_cast<f0r_param_string*>(param) ? *static_cast<f0r_param_string*>(param) : ""; break;
        case kSeed: {
            const double v = *static_cast<f0r_param_double*>(param);
            look.seed = uint64_t(std::llround(v > 1.0 ? v : std::max(0.0, v) * 1000.0));
            break;
        }
        case kCoherence: look.coherence = *static_cast<f0r_param_bool*>(param) >= 0.5; break;
        case kStrokeSize: look.strokeSize = impasto::sliderFactor(*static_cast<f0r_param_double*>(param)); break;
        case kDetail: look.detail = impasto::sliderFactor(*static_cast<f0r_param_double*>(param)); break;
        case kCanvas: {
            const auto* c = static_cast<f0r_param_color_t*>(param);
            look.canvas = {c->r, c->g, c->b};
            break;
        }
        default: break;
    }
}

void f0r_get_param_value(f0r_instance_t instance, f0r_param_t param, int index) {
    auto* in = static_cast<Instance*>(instance);
    if (!in || !param) return;
    const PluginLook& look = in->look;
    switch (index) {
        case kStyle:
            in->style = look.style;
            *static_cast<f0r_param_string*>(param) = const_cast<char*>(in->style.c_str());
            break;
        case kPreset:
            in->preset = look.preset;
            *static_cast<f0r_param_string*>(param) = const_cast<char*>(in->preset.c_str());
            break;
        case kSeed: *static_cast<f0r_param_double*>(param) = double(look.seed) / 1000.0; break;
        case kCoherence: *static_cast<f0r_param_bool*>(param) = look.coherence ? 1.0 : 0.0; break;
        case kStrokeSize: *static_cast<f0r_param_double*>(param) = sliderOf(look.strokeSize); break;
        case kDetail: *static_cast<f0r_param_double*>(param) = sliderOf(look.detail); break;
        case kCanvas: *static_cast<f0r_param_color_t*>(param) = {look.canvas.r, look.canvas.g, look.canvas.b}; break;
        default: break;
    }
}

void f0r_update(f0r_instance_t instance, double time, const uint32_t* inframe, uint32_t* outframe) {
    auto* in = static_cast<Instance*>(instance);
    if (!in) return;
    // Hosts set every parameter before each frame: only a changed look starts a new painting.
    if (!sameLook(in->look, in->painted)) {
        try {
            in->painter->setLook(in->look);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "impasto: %s; the look stays as it was\n", e.what());
        }
        in->painted = in->look;
    }
    const size_t stride = size_t(in->width) * 4;
    in->painter->paint(reinterpret_cast<const uint8_t*>(inframe), stride, time, reinterpret_cast<uint8_t*>(outframe),
                       stride);
}

}  // extern "C"
