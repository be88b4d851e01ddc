// `impasto view`: the loop of the window. A still is painted again whenever a parameter changes; a
// clip plays in a loop with coherence (space pauses, the arrows step); a camera is painted live. The
// panel (Tab hides it) holds the presets, the parameters, the split and debug views and the stage
// timings; `s` saves the look as impasto_view.json, `p` the painting as impasto_view.png.
//
// IMPASTO_VIEW_TRACE=1 prints what happens on stdout, one line each ("view: painted frame 3"), and
// where the seed's + button is, so that a script can drive the window and know when to look.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "base/error.hpp"
#include "config/config.hpp"
#include "config/enum_names.hpp"
#include "edge/environment.hpp"
#include "eval/debug_views.hpp"
#include "frame/frame_painter.hpp"
#include "gpu/context.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_fit.hpp"
#include "io/frame_source.hpp"
#include "io/image_io.hpp"
#include "io/muted_stderr.hpp"
#include "view/param_panel.hpp"
#include "view/view_module.hpp"
#include "view/window.hpp"

namespace impasto::view {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kPanelWidth = 400;
constexpr size_t kHistory = 48;      // input frames kept for the left arrow
constexpr size_t kChartFrames = 90;  // frames in the timings chart
const char* const kSavedLook = "impasto_view.json";
const char* const kSavedPainting = "impasto_view.png";

bool tracing() {
    const char* v = std::getenv("IMPASTO_VIEW_TRACE");
    return v && std::strcmp(v, "1") == 0;
}

void trace(const char* format, auto... args) {
    if (!tracing()) return;
    std::printf(format, args...);
    std::printf("\n");
    std::fflush(stdout);
}

// Frames from a still, a clip (looped) or a camera, at the painting's size.
class Input {
public:
    Input(const std::string& path, std::optional<cv::Size> size) : path_(path), size_(size) {
        if (path.rfind("/dev/video", 0) == 0) {
            const int index = std::atoi(path.c_str() + std::strlen("/dev/video"));
            {
                MutedStderr quiet;  // OpenCV's own warnings about the device; the error below says it in one line
                camera_ = std::make_unique<cv::VideoCapture>(index, cv::CAP_V4L2);
            }
            if (!camera_->isOpened())
                throw Error("cannot open the camera '" + path + "' (V4L2 through OpenCV): no such device, or it is busy");
        } else {
            source_ = FrameSource::open(path);
            still_ = source_->info().frameCount == 1;
        }
    }
    bool still() const { return still_; }
    bool camera() const { return camera_ != nullptr; }

    // The next frame; true when the clip started again (its painting starts again too).
    bool next(cv::Mat& rgb) {
        cv::Mat frame;
        bool restarted = false;
        if (camera_) {
            cv::Mat bgr;
            if (!camera_->read(bgr) || bgr.empty()) throw Error("the camera '" + path_ + "' stopped sending frames");
            cv::cvtColor(bgr, frame, cv::COLOR_BGR2RGB);
        } else if (!source_->read(frame)) {
            source_ = FrameSource::open(path_);
            if (!source_->read(frame)) throw Error("cannot read '" + path_ + "' again from its start");
            restarted = true;
        }
        rgb = fittedFrame(frame, size_);
        return restarted;
    }

private:
    std::string path_;
    std::optional<cv::Size> size_;
    std::unique_ptr<FrameSource> source_;
    std::unique_ptr<cv::VideoCapture> camera_;
    bool still_ = false;
};

enum class DebugView { None, TensorField, Skeletons, Matches };
const char* const kCurlyDebugNames[] = {"none", "tensor field", "stroke skeletons", "feature matches"};
const char* const kImpressionistDebugNames[] = {"none", "orientation field", "strokes (clipped)", "strokes (unclipped)"};

cv::Mat debugPicture(DebugView view, Style style, const cv::Mat& rgb, const FrameResult& r) {
    if (style == Style::Impressionist) {
        if (!r.impressionist) return {};
        switch (view) {
            case DebugView::TensorField: return drawImpressionistHeadings(rgb, *r.impressionist, 12);
            case DebugView::Skeletons: return drawImpressionistStrokes(rgb, *r.impressionist, true, 6);
            case DebugView::Matches: return drawImpressionistStrokes(rgb, *r.impressionist, false, 6);
            case DebugView::None: return {};
        }
    }
    switch (view) {
        case DebugView::TensorField: return drawTensorField(rgb, r.field, 0, 12.f);
        case DebugView::Skeletons: return drawStrokeSkeletons(rgb.size(), r.strokes, -1);
        // Where each matched feature was (red) and is (green): the motion the strokes ride on.
        case DebugView::Matches: return drawAnchorWarp(rgb, r.featureMatches.previous, r.featureMatches.current);
        case DebugView::None: return {};
    }
    return {};
}

class ViewApp {
public:
    ViewApp(const ViewRequest& request)
        : request_(request), params_(paramsFromJson(nlohmann::json::parse(request.paramsJson), defaultParams())),
          preset_(request.presetName) {}

    int run();

private:
    void onKey(int key);
    void paintNext(bool advance);
    void repaint();
    void drawUi();
    void drawPanel();
    void compose();
    void say(const std::string& message);
    void setSplit(bool split);

    ViewRequest request_;
    PaintParams params_;
    std::string preset_;
    std::unique_ptr<Input> input_;
    cv::Size size_;
    std::unique_ptr<gpu::Context> ctx_;
    std::unique_ptr<Window> window_;
    std::unique_ptr<FramePainter> painter_;
    std::deque<cv::Mat> history_;  // the input frames painted last, for the left arrow
    size_t cursor_ = 0;            // the shown frame in history_
    cv::Mat paintingRgb_, picture_;
    FrameResult result_;
    int frameIndex_ = -1;  // of the clip, from 0
    int painted_ = 0;
    bool paramsChanged_ = true, paused_ = false, step_ = false, stepBack_ = false;
    bool panel_ = true, split_ = false, dirtyPicture_ = true;
    DebugView debug_ = DebugView::None;
    float debugOpacity_ = 1.f;
    std::string paramError_, message_;
    Clock::time_point messageUntil_{}, firstPainted_{}, lastPainted_{};
    double paintMsTotal_ = 0;
    std::map<std::string, std::deque<float>> chart_;
};

void ViewApp::say(const std::string& message) {
    message_ = message;
    messageUntil_ = Clock::now() + std::chrono::seconds(4);
    trace("view: %s", message.c_str());
}

void ViewApp::onKey(int key) {
    switch (key) {
        case GLFW_KEY_ESCAPE: window_->close(); break;
        case GLFW_KEY_TAB: panel_ = !panel_; break;
        case GLFW_KEY_SPACE: paused_ = !paused_; break;
        case GLFW_KEY_RIGHT: step_ = true; break;
        case GLFW_KEY_LEFT: stepBack_ = true; break;
        case GLFW_KEY_S:
            try {
                writeTextAtomic(kSavedLook, toJson(params_).dump(2) + "\n");
                say(std::string("saved the look as ") + kSavedLook + " (impasto paint --config " + kSavedLook + ")");
            } catch (const Error& e) {
                say(std::string("could not save: ") + e.what());
            }
            break;
        case GLFW_KEY_P:
            try {
                if (paintingRgb_.empty()) break;
                writeImageAtomic(kSavedPainting, paintingRgb_);
                say(std::string("wrote the painting to ") + kSavedPainting);
            } catch (const Error& e) {
                say(std::string("could not write the painting: ") + e.what());
            }
            break;
        default: break;
    }
}

// Paints the current frame (advance: the next one first).
void ViewApp::paintNext(bool advance) {
    if (advance || history_.empty()) {
        if (cursor_ + 1 < history_.size()) {
            ++cursor_;
        } else {
            cv::Mat rgb;
            if (input_->next(rgb)) {
                painter_->reset();
                frameIndex_ = -1;
            }
            history_.push_back(rgb);
            if (history_.size() > kHistory) history_.pop_front();
            cursor_ = history_.size() - 1;
        }
        ++frameIndex_;
    }
    const auto start = Clock::now();
    result_ = painter_->paint(history_[cursor_]);
    paintMsTotal_ += std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    cv::cvtColor(result_.painting, paintingRgb_, cv::COLOR_RGBA2RGB);
    for (const auto& [stage, ms] : result_.stagesMs) {
        std::deque<float>& series = chart_[stageName(stage)];
        series.push_back(float(ms));
        if (series.size() > kChartFrames) series.pop_front();
    }
    ++painted_;
    lastPainted_ = Clock::now();
    if (painted_ == 1) firstPainted_ = lastPainted_;
    dirtyPicture_ = true;
}

void ViewApp::compose() {
    const cv::Mat& rgb = history_[cursor_];
    cv::Mat shown = paintingRgb_;
    if (debug_ != DebugView::None) {
        const cv::Mat picture = debugPicture(debug_, params_.style, rgb, result_);
        if (!picture.empty() && picture.size() == shown.size()) {
            cv::Mat mixed;
            cv::addWeighted(paintingRgb_, 1.0 - debugOpacity_, picture, debugOpacity_, 0, mixed);
            shown = mixed;
        }
    }
    if (split_) cv::hconcat(rgb, shown, picture_);
    else picture_ = shown;
    dirtyPicture_ = false;
}

void ViewApp::drawPanel() {
    const cv::Size win = window_->size();
    ImGui::SetNextWindowPos(ImVec2(float(std::max(0, win.width - kPanelWidth)), 0.f));
    ImGui::SetNextWindowSize(ImVec2(float(kPanelWidth), float(win.height)));
    ImGui::Begin("impasto", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    ImGui::PushItemWidth(kPanelWidth * 0.48f);  // room for the longest keys beside their widgets
    ImGui::TextWrapped("%s  %dx%d  %s", request_.input, size_.width, size_.height, ctx_->deviceName().c_str());
    if (input_->still())
        ImGui::Text("still, %zu strokes, painted in %.0f ms", result_.strokeCount(), result_.totalMs);
    else
        ImGui::Text("frame %d%s, %zu strokes, %.0f ms", frameIndex_, paused_ ? " (paused)" : "", result_.strokeCount(),
                    result_.totalMs);

    if (ImGui::BeginCombo("preset", preset_.c_str())) {
        for (const std::string& name : presetNames())
            if (ImGui::Selectable(name.c_str(), name == preset_)) {
                preset_ = name;
                params_ = presetParams(name);
                paramsChanged_ = true;
            }
        ImGui::EndCombo();
    }
    bool split = split_;
    if (ImGui::Checkbox("split view (original | painting)", &split)) setSplit(split);
    const char* const* names = params_.style == Style::Curly ? kCurlyDebugNames : kImpressionistDebugNames;
    int debug = int(debug_);
    if (ImGui::Combo("debug view", &debug, names, 4)) {
        debug_ = DebugView(debug);
        dirtyPicture_ = true;
    }
    if (debug_ != DebugView::None && ImGui::SliderFloat("overlay opacity", &debugOpacity_, 0.f, 1.f))
        dirtyPicture_ = true;

    if (ImGui::CollapsingHeader("stage timings (ms)", ImGuiTreeNodeFlags_DefaultOpen)) {
        for (const auto& [name, series] : chart_) {
            const std::vector<float> values(series.begin(), series.end());
            float top = 1.f;
            for (float v : values) top = std::max(top, v);
            char overlay[48];
            std::snprintf(overlay, sizeof overlay, "%.1f", values.empty() ? 0.f : values.back());
            ImGui::PlotLines(name.c_str(), values.data(), int(values.size()), 0, overlay, 0.f, top * 1.1f,
                             ImVec2(0.f, 22.f));
        }
    }
    if (ImGui::CollapsingHeader("parameters", ImGuiTreeNodeFlags_DefaultOpen)) {
        if (drawParamPanel(params_, paramError_)) paramsChanged_ = true;
        if (!paramError_.empty()) ImGui::TextColored(ImVec4(1.f, 0.4f, 0.3f, 1.f), "%s", paramError_.c_str());
    }
    ImGui::Separator();
    ImGui::TextDisabled("Tab panel  s save look  p save painting  Esc quit");
    if (!input_->still()) ImGui::TextDisabled("space pause  left/right step a frame");
    ImGui::PopItemWidth();
    ImGui::End();
}

void ViewApp::drawUi() {
    window_->beginUi();
    if (panel_) drawPanel();
    if (Clock::now() < messageUntil_) {
        ImGui::SetNextWindowPos(ImVec2(8.f, float(window_->size().height) - 8.f), 0, ImVec2(0.f, 1.f));
        ImGui::SetNextWindowBgAlpha(0.75f);
        ImGui::Begin("message", nullptr,
                     ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoInputs |
                         ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav);
        ImGui::TextUnformatted(message_.c_str());
        ImGui::End();
    }
}

void ViewApp::setSplit(bool split) {
    split_ = split;
    dirtyPicture_ = true;
}

int ViewApp::run() {
    std::optional<cv::Size> size;
    if (request_.width > 0 && request_.height > 0) size = cv::Size(request_.width, request_.height);
    input_ = std::make_unique<Input>(request_.input, size);
    cv::Mat first;
    input_->next(first);
    size_ = first.size();
    history_.push_back(first);
    frameIndex_ = 0;

    WindowSystem windows;  // before the device, whose queue must present to its windows
    gpu::ContextOptions options = contextOptionsFromEnvironment(request_.device);
    windows.addPresentationNeeds(options);
    ctx_ = std::make_unique<gpu::Context>(options);
    const uint32_t limit = ctx_->properties().limits.maxImageDimension2D;
    if (uint32_t(size_.width) > limit || uint32_t(size_.height) > limit)
        throw Error(std::string("'") + request_.input + "' is " + std::to_string(size_.width) + "x" +
                    std::to_string(size_.height) + ", beyond the device's maxImageDimension2D: use --size");
    // Room for the split view and the panel beside the picture.
    const int width = 2 * size_.width + kPanelWidth, height = std::max(size_.height, 640);
    window_ = std::make_unique<Window>(*ctx_, std::string("impasto view: ") + request_.input, width, height,
                                       [this](int key, int) { onKey(key); });

    const size_t threads = cpuThreadsFromEnvironment();
    int presented = 0;
    while (!window_->shouldClose()) {
        if (input_->still() && !paramsChanged_) glfwWaitEventsTimeout(0.1);
        else glfwPollEvents();
        bool paint = false, advance = false;
        if (paramsChanged_) {
            painter_ = makeFramePainter(*ctx_, uint32_t(size_.width), uint32_t(size_.height), params_, threads);
            paramsChanged_ = false;
            paint = true;  // the same frame again, with the new look
        }
        if (!input_->still()) {
            if (stepBack_ && cursor_ > 0) {
                --cursor_;
                --frameIndex_;
                paint = true;
            } else if (!paused_ || step_) {
                paint = true;
                advance = painted_ > 0;
            }
        }
        step_ = stepBack_ = false;
        if (paint) paintNext(advance);
        if (dirtyPicture_) compose();
        drawUi();
        window_->present(picture_);
        ++presented;
        // ImGui lays a window out in its first frame and draws it where it stays from the second on.
        float x = 0, y = 0;
        if (presented == 3 && seedStepButton(x, y)) trace("view: seed + button at %.0f %.0f", x, y);
        if (paint) trace("view: painted frame %d", frameIndex_);
        if (request_.frames > 0 && painted_ >= request_.frames) break;
    }
    if (request_.printFps) {
        const double seconds = std::chrono::duration<double>(lastPainted_ - firstPainted_).count();
        const double fps = painted_ > 1 && seconds > 0 ? (painted_ - 1) / seconds : 0.0;
        std::fprintf(stderr, "impasto view: %d frames painted at %dx%d, %.2f frames per second, %.0f ms painting per frame, on %s\n",
                     painted_, size_.width, size_.height, fps, painted_ ? paintMsTotal_ / painted_ : 0.0,
                     ctx_->deviceName().c_str());
    }
    if (gpu::Context::validationMessageCount() > 0) {
        std::fprintf(stderr, "impasto: %llu Vulkan validation messages\n",
                     static_cast<unsigned long long>(gpu::Context::validationMessageCount()));
        return 1;
    }
    return 0;
}

}  // namespace
}  // namespace impasto::view

extern "C" __attribute__((visibility("default"))) int impasto_view_run_v1(const impasto::view::ViewRequest* request) {
    try {
        impasto::view::ViewApp app(*request);
        return app.run();
    } catch (const impasto::Error& e) {
        std::fprintf(stderr, "impasto: %s\n", e.what());
        return e.exitCode();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "impasto: internal error: %s\n", e.what());
        return 1;
    }
}
