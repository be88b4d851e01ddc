#include "cli/paint_command.hpp"

#include <cstdio>
#include <filesystem>
#include <regex>
#include <system_error>

#include <opencv2/imgproc.hpp>

#include "eval/debug_views.hpp"
#include "frame/curly_painter.hpp"
#include "gpu/context.hpp"
#include "impasto/config.hpp"
#include "impasto/error.hpp"
#include "io/image_io.hpp"
#include "io/stroke_dump.hpp"
#include "io/timings_json.hpp"

namespace impasto::cli {
namespace {

namespace fs = std::filesystem;

cv::Size parseSize(const std::string& text) {
    static const std::regex pattern(R"((\d{1,6})x(\d{1,6}))");
    std::smatch m;
    if (!std::regex_match(text, m, pattern))
        throw UsageError("invalid --size '" + text + "': expected WxH, e.g. 1024x768");
    int w = std::stoi(m[1]), h = std::stoi(m[2]);
    if (w <= 0 || h <= 0) throw UsageError("invalid --size '" + text + "': width and height must be positive");
    return {w, h};
}

PaintParams resolveParams(const PaintOptions& o) {
    PaintParams p = presetParams(o.preset);
    if (!o.config.empty()) p = loadConfigFile(o.config, p);
    if (o.seed) p.seed = *o.seed;
    if (o.canvas) p.canvas = parseHexColour(*o.canvas);
    if (o.style == "impressionist")
        throw UsageError("--style impressionist is not implemented yet; use --style curly");
    if (o.style != "curly") throw UsageError("unknown --style '" + o.style + "': expected curly or impressionist");
    if (o.coherence != "on" && o.coherence != "off")
        throw UsageError("invalid --coherence '" + o.coherence + "': expected on or off");
    if (p.curly.layers.empty()) throw UsageError("the parameters define no painting layers");
    return p;
}

void checkInput(const std::string& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error("cannot read '" + path + "': no such file");
    if (fs::is_directory(path, ec))
        throw UsageError("'" + path + "' is a folder; image sequences are not supported yet (give one image)");
    if (!isImagePath(path))
        throw UsageError("'" + path + "': video input is not supported yet; give an image (png, jpg, tif, exr, ...)");
}

void checkOutputs(const PaintOptions& o) {
    std::error_code ec;
    if (fs::exists(o.output, ec) && fs::equivalent(o.input, o.output, ec))
        throw UsageError("output '" + o.output + "' is the input: choose another output name");
    checkImageOutputPath(o.output);
    if (!o.timings.empty()) {
        fs::path dir = fs::path(o.timings).parent_path();
        if (!dir.empty() && !fs::is_directory(dir, ec))
            throw Error("cannot write timings '" + o.timings + "': folder '" + dir.string() + "' does not exist");
    }
    if (!o.dumpStrokes.empty()) prepareStrokeDumpDir(o.dumpStrokes);
}

void writeDebugViews(const std::string& dir, const cv::Mat& rgb, const FrameResult& r) {
    int finest = 0;
    writeDebugPng(dir, "tensor_field", drawTensorField(rgb, r.field, finest, 12.f));
    writeDebugPng(dir, "skeletons", drawStrokeSkeletons(rgb.size(), r.strokes, -1));
    for (size_t l = 0; l < r.detail.size(); ++l) {
        writeDebugPng(dir, "skeletons_layer" + std::to_string(l), drawStrokeSkeletons(rgb.size(), r.strokes, int(l)));
        writeDebugPng(dir, "detail_layer" + std::to_string(l), drawDetailClasses(rgb, r.detail[l]));
    }
}

}  // namespace

void addPaintCommand(CLI::App& app, PaintOptions& o) {
    std::string presets;
    for (auto& n : presetNames()) presets += (presets.empty() ? "" : ", ") + n;
    CLI::App* cmd = app.add_subcommand("paint", "Paint an image with brush strokes");
    cmd->add_option("INPUT", o.input, "Image to paint (png, jpg, tif, exr, ... via OpenImageIO)")->required();
    cmd->add_option("OUTPUT", o.output, "Painting to write; the format follows the extension")->required();
    cmd->add_option("--style", o.style, "curly (Chen 2011) or impressionist (Litwinowicz 1997)")->capture_default_str();
    cmd->add_option("--seed", o.seed, "Random seed: same input + seed + device gives identical output");
    cmd->add_option("--size", o.size, "Resize the input to WxH first, e.g. 1024x768");
    cmd->add_option("--frames", o.frames, "Stop after N frames (video input)");
    cmd->add_option("--canvas", o.canvas, "Canvas colour under the strokes, #RRGGBB (default #FFFFFF)");
    cmd->add_option("--dump-strokes", o.dumpStrokes, "Write DIR/strokes_00000.csv (id,layer,x,y) per frame");
    cmd->add_option("--timings", o.timings, "Write per-stage milliseconds to FILE.json");
    cmd->add_option("--preset", o.preset, "Named parameter set: " + presets)->capture_default_str();
    cmd->add_option("--config", o.config, "JSON parameter file (see `impasto config`); overrides the preset");
    cmd->add_option("--debug-dir", o.debugDir, "Write PNGs of the tensor field, stroke skeletons, detail classes");
    cmd->add_option("--device", o.device, "Vulkan device: index or part of its name (default: the best GPU)");
    cmd->add_option("--coherence", o.coherence, "on|off: off paints every video frame from scratch")
        ->capture_default_str();
    cmd->add_flag("--quiet,-q", o.quiet, "No summary on stderr");
}

int runPaint(const PaintOptions& o) {
    // Everything that can be checked is checked before the long work, so a typo costs nothing.
    PaintParams params = resolveParams(o);
    if (o.frames < 0) throw UsageError("invalid --frames " + std::to_string(o.frames) + ": must be 0 or more");
    std::optional<cv::Size> size;
    if (!o.size.empty()) size = parseSize(o.size);
    checkInput(o.input);
    checkOutputs(o);

    cv::Mat rgb = readImageRgb8(o.input);
    if (size && rgb.size() != *size) {
        cv::Mat resized;
        cv::resize(rgb, resized, *size, 0, 0, size->area() < rgb.size().area() ? cv::INTER_AREA : cv::INTER_CUBIC);
        rgb = resized;
    }

    gpu::ContextOptions contextOptions;
    contextOptions.device = o.device;
    gpu::Context ctx(contextOptions);
    uint32_t limit = ctx.properties().limits.maxImageDimension2D;
    if (uint32_t(rgb.cols) > limit || uint32_t(rgb.rows) > limit)
        throw Error("'" + o.input + "' is " + std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows) +
                    ", beyond the device's maxImageDimension2D of " + std::to_string(limit) +
                    ": use --size to paint it smaller");

    CurlyPainter painter(ctx, uint32_t(rgb.cols), uint32_t(rgb.rows), params);
    FrameResult result = painter.paint(rgb);

    cv::Mat out;
    cv::cvtColor(result.painting, out, cv::COLOR_RGBA2RGB);
    writeImageAtomic(o.output, out);
    if (!o.dumpStrokes.empty()) writeStrokeDump(o.dumpStrokes, 0, result.strokes);
    if (!o.timings.empty()) {
        TimingReport report{ctx.deviceName(), ctx.driverDescription(), o.style, rgb.cols, rgb.rows, {}};
        report.frames.push_back({0, result.strokes.size(), result.plan.strokesPerLayer, result.quadsPerLayer,
                                 result.stagesMs, result.passesMs, result.totalMs});
        writeTimingsJson(o.timings, report);
    }
    if (!o.debugDir.empty()) writeDebugViews(o.debugDir, rgb, result);

    if (!o.quiet) {
        std::string layers;
        for (size_t l = 0; l < params.curly.layers.size(); ++l)
            layers += (l ? ", " : "") + params.curly.layers[l].name + " " +
                      std::to_string(l < result.plan.strokesPerLayer.size() ? result.plan.strokesPerLayer[l] : 0);
        std::fprintf(stderr, "impasto: painted '%s' -> '%s': %dx%d, %zu strokes (%s), %.0f ms on %s\n",
                     o.input.c_str(), o.output.c_str(), rgb.cols, rgb.rows, result.strokes.size(), layers.c_str(),
                     result.totalMs, ctx.deviceName().c_str());
    }
    return 0;
}

}  // namespace impasto::cli
