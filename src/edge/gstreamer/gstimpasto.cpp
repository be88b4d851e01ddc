// The GStreamer element "impastopaint": a GstVideoFilter on RGBA, RGBx, BGRA and BGRx that paints each
// buffer, with coherence across buffers in order. A seek, a flush or a discontinuity starts a new
// painting; a device that cannot be made is an element error (the pipeline stops with a message), a
// frame that fails to paint passes through with a warning. Painting is synchronous: no latency is
// added, and with QoS on, the base class drops buffers that are already late.
#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <string>

#include <gst/gst.h>
#include <gst/video/gstvideofilter.h>
#include <gst/video/video.h>
#include <opencv2/imgproc.hpp>

#include "edge/plugin_painter.hpp"

namespace {

struct State {
    impasto::PluginLook look;
    std::unique_ptr<impasto::PluginPainter> painter;
    bool lookChanged = false;
    std::string warned;  // the last failure posted as a warning
    cv::Mat rgbaIn, rgbaOut;  // BGR-ordered formats are painted through these
};

}  // namespace

G_BEGIN_DECLS

#define IMPASTO_TYPE_PAINT (impasto_paint_get_type())
G_DECLARE_FINAL_TYPE(ImpastoPaint, impasto_paint, IMPASTO, PAINT, GstVideoFilter)

struct _ImpastoPaint {
    GstVideoFilter parent;
    State* state;
};

G_DEFINE_TYPE(ImpastoPaint, impasto_paint, GST_TYPE_VIDEO_FILTER)

G_END_DECLS

namespace {

enum Property { kPropStyle = 1, kPropPreset, kPropSeed, kPropCoherence, kPropStrokeSize, kPropDetail, kPropCanvas };

#define IMPASTO_FORMATS "{ RGBA, RGBx, BGRA, BGRx }"

GstStaticPadTemplate kSinkTemplate =
    GST_STATIC_PAD_TEMPLATE("sink", GST_PAD_SINK, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(IMPASTO_FORMATS)));
GstStaticPadTemplate kSrcTemplate =
    GST_STATIC_PAD_TEMPLATE("src", GST_PAD_SRC, GST_PAD_ALWAYS, GST_STATIC_CAPS(GST_VIDEO_CAPS_MAKE(IMPASTO_FORMATS)));

GST_DEBUG_CATEGORY_STATIC(impasto_debug);
#define GST_CAT_DEFAULT impasto_debug

void setProperty(GObject* object, guint id, const GValue* value, GParamSpec* spec) {
    ImpastoPaint* self = IMPASTO_PAINT(object);
    impasto::PluginLook& look = self->state->look;
    GST_OBJECT_LOCK(self);
    switch (id) {
        case kPropStyle: look.style = g_value_get_string(value) ? g_value_get_string(value) : ""; break;
        case kPropPreset: look.preset = g_value_get_string(value) ? g_value_get_string(value) : ""; break;
        case kPropSeed: look.seed = g_value_get_uint(value); break;
        case kPropCoherence: look.coherence = g_value_get_boolean(value); break;
        case kPropStrokeSize: look.strokeSize = g_value_get_double(value); break;
        case kPropDetail: look.detail = g_value_get_double(value); break;
        case kPropCanvas: {
            const guint rgb = g_value_get_uint(value);
            look.canvas = {float((rgb >> 16) & 255u) / 255.f, float((rgb >> 8) & 255u) / 255.f, float(rgb & 255u) / 255.f};
            break;
        }
        default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, spec); break;
    }
    self->state->lookChanged = true;
    GST_OBJECT_UNLOCK(self);
}

void getProperty(GObject* object, guint id, GValue* value, GParamSpec* spec) {
    ImpastoPaint* self = IMPASTO_PAINT(object);
    const impasto::PluginLook& look = self->state->look;
    GST_OBJECT_LOCK(self);
    switch (id) {
        case kPropStyle: g_value_set_string(value, look.style.c_str()); break;
        case kPropPreset: g_value_set_string(value, look.preset.c_str()); break;
        case kPropSeed: g_value_set_uint(value, guint(look.seed)); break;
        case kPropCoherence: g_value_set_boolean(value, look.coherence); break;
        case kPropStrokeSize: g_value_set_double(value, look.strokeSize); break;
        case kPropDetail: g_value_set_double(value, look.detail); break;
        case kPropCanvas: {
            const auto channel = [](float c) { return guint(std::lround(std::clamp(c, 0.f, 1.f) * 255.f)); };
            g_value_set_uint(value, channel(look.canvas.r) << 16 | channel(look.canvas.g) << 8 | channel(look.canvas.b));
            break;
        }
        default: G_OBJECT_WARN_INVALID_PROPERTY_ID(object, id, spec); break;
    }
    GST_OBJECT_UNLOCK(self);
}

// Caps are known: the painter for frames of their size, on a device of its own.
gboolean setInfo(GstVideoFilter* filter, GstCaps*, GstVideoInfo* in, GstCaps*, GstVideoInfo*) {
    ImpastoPaint* self = IMPASTO_PAINT(filter);
    State& s = *self->state;
    try {
        GST_OBJECT_LOCK(self);
        const impasto::PluginLook look = s.look;
        s.lookChanged = false;
        GST_OBJECT_UNLOCK(self);
        s.painter = std::make_unique<impasto::PluginPainter>(uint32_t(GST_VIDEO_INFO_WIDTH(in)),
                                                             uint32_t(GST_VIDEO_INFO_HEIGHT(in)), look);
        GST_INFO_OBJECT(self, "painting on %s", s.painter->deviceDescription().c_str());
        return TRUE;
    } catch (const std::exception& e) {
        s.painter.reset();
        GST_ELEMENT_ERROR(self, LIBRARY, INIT, ("impastopaint cannot start: %s", e.what()), (nullptr));
        return FALSE;
    }
}

GstFlowReturn transformFrame(GstVideoFilter* filter, GstVideoFrame* in, GstVideoFrame* out) {
    ImpastoPaint* self = IMPASTO_PAINT(filter);
    State& s = *self->state;
    if (!s.painter) return GST_FLOW_NOT_NEGOTIATED;
    GST_OBJECT_LOCK(self);
    const bool changed = s.lookChanged;
    const impasto::PluginLook look = s.look;
    s.lookChanged = false;
    GST_OBJECT_UNLOCK(self);
    if (changed) {
        try {
            s.painter->setLook(look);
        } catch (const std::exception& e) {
            GST_ELEMENT_WARNING(self, LIBRARY, SETTINGS, ("impastopaint: %s; the look stays as it was", e.what()),
                                (nullptr));
        }
    }
    if (GST_BUFFER_FLAG_IS_SET(in->buffer, GST_BUFFER_FLAG_DISCONT)) s.painter->restart();
    const GstClockTime pts = GST_BUFFER_PTS(in->buffer);
    const double seconds = GST_CLOCK_TIME_IS_VALID(pts) ? double(pts) / double(GST_SECOND) : 0.0;
    const int width = GST_VIDEO_FRAME_WIDTH(in), height = GST_VIDEO_FRAME_HEIGHT(in);
    auto* src = static_cast<uint8_t*>(GST_VIDEO_FRAME_PLANE_DATA(in, 0));
    auto* dst = static_cast<uint8_t*>(GST_VIDEO_FRAME_PLANE_DATA(out, 0));
    const size_t srcStride = size_t(GST_VIDEO_FRAME_PLANE_STRIDE(in, 0));
    const size_t dstStride = size_t(GST_VIDEO_FRAME_PLANE_STRIDE(out, 0));
    const GstVideoFormat format = GST_VIDEO_FRAME_FORMAT(in);
    bool ok;
    if (format == GST_VIDEO_FORMAT_BGRA || format == GST_VIDEO_FORMAT_BGRx) {
        cv::cvtColor(cv::Mat(height, width, CV_8UC4, src, srcStride), s.rgbaIn, cv::COLOR_BGRA2RGBA);
        s.rgbaOut.create(height, width, CV_8UC4);
        ok = s.painter->paint(s.rgbaIn.data, s.rgbaIn.step, seconds, s.rgbaOut.data, s.rgbaOut.step);
        cv::Mat target(height, width, CV_8UC4, dst, dstStride);
        cv::cvtColor(s.rgbaOut, target, cv::COLOR_RGBA2BGRA);
    } else {
        ok = s.painter->paint(src, srcStride, seconds, dst, dstStride);
    }
    if (!ok && s.warned != s.painter->lastError()) {
        s.warned = s.painter->lastError();
        GST_ELEMENT_WARNING(self, LIBRARY, FAILED,
                            ("impastopaint: %s; frames pass through unpainted", s.warned.c_str()), (nullptr));
    }
    return GST_FLOW_OK;
}

// A seek or a flush: what comes next does not follow what was painted.
gboolean sinkEvent(GstBaseTransform* transform, GstEvent* event) {
    ImpastoPaint* self = IMPASTO_PAINT(transform);
    const GstEventType type = GST_EVENT_TYPE(event);
    if ((type == GST_EVENT_FLUSH_STOP || type == GST_EVENT_SEGMENT) && self->state->painter) self->state->painter->restart();
    return GST_BASE_TRANSFORM_CLASS(impasto_paint_parent_class)->sink_event(transform, event);
}

gboolean stop(GstBaseTransform* transform) {
    IMPASTO_PAINT(transform)->state->painter.reset();
    return TRUE;
}

void finalize(GObject* object) {
    delete IMPASTO_PAINT(object)->state;
    G_OBJECT_CLASS(impasto_paint_parent_class)->finalize(object);
}

}  // namespace

static void impasto_paint_class_init(ImpastoPaintClass* klass) {
    GObjectClass* object = G_OBJECT_CLASS(klass);
    object->set_property = setProperty;
    object->get_property = getProperty;
    object->finalize = finalize;
    const auto flags = GParamFlags(G_PARAM_READWRITE | G_PARAM_STATIC_STRINGS | GST_PARAM_MUTABLE_PLAYING);
    g_object_class_install_property(
        object, kPropStyle,
        g_param_spec_string("style", "Style", "curly (Chen 2011, long curved strokes) or impressionist (Litwinowicz 1997)",
                            "curly", flags));
    g_object_class_install_property(
        object, kPropPreset,
        g_param_spec_string("preset", "Preset",
                            "Named parameter set: default, fine, bold, paper, impressionist, fat, plate5, plate6 "
                            "(empty: the style's own)",
                            "", flags));
    g_object_class_install_property(
        object, kPropSeed, g_param_spec_uint("seed", "Seed", "The strokes' random seed", 0, G_MAXUINT, 1, flags));
    g_object_class_install_property(
        object, kPropCoherence,
        g_param_spec_boolean("coherence", "Coherence",
                             "Strokes follow the video from frame to frame (false: each frame painted afresh)", TRUE,
                             flags));
    g_object_class_install_property(
        object, kPropStrokeSize,
        g_param_spec_double("stroke-size", "Stroke size", "Times the preset's stroke widths, lengths and spacing", 0.25,
                            4.0, 1.0, flags));
    g_object_class_install_property(
        object, kPropDetail,
        g_param_spec_double("detail", "Detail",
                            "Above 1 paints more of the fine strokes (impressionist: denser strokes)", 0.25, 4.0, 1.0,
                            flags));
    g_object_class_install_property(
        object, kPropCanvas,
        g_param_spec_uint("canvas", "Canvas", "The canvas colour under the strokes, 0xRRGGBB", 0, 0xFFFFFF, 0xFFFFFF,
                          flags));

    GstElementClass* element = GST_ELEMENT_CLASS(klass);
    gst_element_class_set_static_metadata(
        element, "Impasto paint", "Filter/Effect/Video",
        "Paints the video with brush strokes that stay on what they paint from frame to frame", "Impasto");
    gst_element_class_add_static_pad_template(element, &kSinkTemplate);
    gst_element_class_add_static_pad_template(element, &kSrcTemplate);

    GstBaseTransformClass* transform = GST_BASE_TRANSFORM_CLASS(klass);
    transform->sink_event = sinkEvent;
    transform->stop = stop;
    transform->passthrough_on_same_caps = FALSE;
    GstVideoFilterClass* filter = GST_VIDEO_FILTER_CLASS(klass);
    filter->set_info = setInfo;
    filter->transform_frame = transformFrame;
}

static void impasto_paint_init(ImpastoPaint* self) {
    self->state = new State();
    gst_base_transform_set_qos_enabled(GST_BASE_TRANSFORM(self), TRUE);
}

static gboolean plugin_init(GstPlugin* plugin) {
    GST_DEBUG_CATEGORY_INIT(impasto_debug, "impastopaint", 0, "Impasto painting");
    return gst_element_register(plugin, "impastopaint", GST_RANK_NONE, IMPASTO_TYPE_PAINT);
}

#define PACKAGE "impasto"
GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, impasto,
                  "Paints video with coherent brush strokes (Chen 2011, Litwinowicz 1997)", plugin_init, "0.1.0",
                  "unknown", "impasto", "impasto")
