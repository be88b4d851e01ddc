#include "cli/view_command.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "base/error.hpp"
#include "cli/size_option.hpp"
#include "config/config.hpp"
#include "io/module_loader.hpp"
#include "view/view_module.hpp"

namespace impasto::cli {
namespace fs = std::filesystem;

namespace {

view::ViewEntry loadViewModule() {
#ifdef IMPASTO_VIEW_MODULE
    return reinterpret_cast<view::ViewEntry>(loadModuleEntry("libimpasto_view.so", IMPASTO_VIEW_ENTRY,
                                                             IMPASTO_VIEW_MODULE, "the window module of impasto view"));
#else
    throw Error("this impasto was built without its window (impasto view needs libglfw3-dev and libimgui-dev)");
#endif
}

}  // namespace

void addViewCommand(CLI::App& app, ViewOptions& o) {
    CLI::App* cmd = app.add_subcommand("view", "Paint a still, a clip or a camera live in a window, tune the look, save it");
    cmd->add_option("INPUT", o.look.input, "Image, video, pattern or folder (as for paint), or a camera: /dev/video0")
        ->required();
    addLookOptions(*cmd, o.look);
    cmd->add_option("--frames", o.frames, "Quit after painting N frames (0 = until Escape), e.g. to measure")
        ->capture_default_str();
    cmd->add_flag("--fps", o.fps, "On exit, print the frames per second the window painted");
    cmd->add_option("--device", o.look.device, "Vulkan device: index or part of its name (default: the best GPU)");
    cmd->footer("\nKeys: Tab hides the panel, s saves the look as impasto_view.json (for --config), p writes\n"
                "the painting as impasto_view.png, space pauses a clip, left/right step a frame, Escape quits.\n"
                "Examples:\n"
                "  impasto view photo.jpg --size 640x480\n"
                "  impasto view clip.mp4 --preset bold\n"
                "  impasto paint photo.jpg painted.png --size 640x480 --config impasto_view.json");
}

int runView(const ViewOptions& o) {
    const PaintParams params = resolveParams(o.look);
    if (o.frames < 0) throw UsageError("invalid --frames " + std::to_string(o.frames) + ": must be 0 or more");
    std::optional<cv::Size> size;
    if (!o.look.size.empty()) size = parseSize(o.look.size);
    std::error_code ec;
    if (o.look.input.rfind("/dev/video", 0) != 0 && !fs::exists(o.look.input, ec) &&
        o.look.input.find('%') == std::string::npos)
        throw Error("cannot read '" + o.look.input + "': no such file");
    const std::string json = toJson(params).dump();
    view::ViewRequest request;
    request.input = o.look.input.c_str();
    request.width = size ? size->width : 0;
    request.height = size ? size->height : 0;
    request.paramsJson = json.c_str();
    request.presetName = o.look.preset.c_str();
    request.device = o.look.device.c_str();
    request.frames = o.frames;
    request.printFps = o.fps;
    return loadViewModule()(&request);
}

}  // namespace impasto::cli
