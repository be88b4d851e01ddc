#include "cli/bench_command.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "base/error.hpp"
#include "bench/bench_run.hpp"
#include "edge/environment.hpp"
#include "cli/size_option.hpp"
#include "config/config.hpp"
#include "config/enum_names.hpp"
#include "gpu/context.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_range.hpp"
#include "io/frame_source.hpp"

namespace impasto::cli {
namespace {

namespace fs = std::filesystem;

// out.svg -> out_640x480.svg: one chart per size.
std::string chartPath(const std::string& svg, const std::string& size) {
    const fs::path p(svg);
    return (p.parent_path() / (p.stem().string() + "_" + size + p.extension().string())).string();
}

}  // namespace

void addBenchCommand(CLI::App& app, BenchCommandOptions& o) {
    CLI::App* cmd = app.add_subcommand("bench", "Per-stage timings of a clip at chosen sizes, peers side by side");
    cmd->add_option("INPUT", o.input, "A video, image sequence, folder or image to paint")->required();
    cmd->add_option("--known-motion", o.knownMotion,
                    "Also paint a virtual camera moving over this photo (a clip whose motion is known)");
    cmd->add_option("--style", o.style, "curly, impressionist or both")->capture_default_str();
    cmd->add_option("--size", o.sizes, "WxH, repeatable (default 640x480 1024x768 1440x1050 1920x1080)");
    cmd->add_option("--frames", o.frames, "Measured frames per run")->capture_default_str();
    cmd->add_option("--range", o.range, "A:B paints the input's frames [A, B) (from 0), looped when a run needs more");
    cmd->add_option("--warmup", o.warmup, "Frames painted first and not measured")->capture_default_str();
    cmd->add_option("--peers", o.peers, "on|off: G'MIC fx_brushify, OpenCV oilPainting and stylization")
        ->capture_default_str();
    cmd->add_option("--peer-frames", o.peerFrames, "Frames the peers paint (G'MIC takes seconds per frame)")
        ->capture_default_str();
    cmd->add_option("--json", o.json, "Write every figure to FILE.json (DESIGN.md timings schema per run, plus more)");
    cmd->add_option("--svg", o.svg, "Write a stacked-bar chart per size: FILE_WxH.svg");
    cmd->add_option("--device", o.device, "Vulkan device: index or part of its name (default: the best GPU)");
    cmd->add_option("--config", o.config,
                    "JSON parameter file (see `impasto config`) over both styles' presets; --style picks the style");
    cmd->add_flag("-q,--quiet", o.quiet, "No progress on stderr");
}

int runBench(const BenchCommandOptions& o) {
    BenchOptions b;
    if (o.style == "both") {
        b.styles.clear();
        for (const auto& [style, name] : enumNames<Style>()) b.styles.push_back(style);
    } else if (const std::optional<Style> style = enumFromName<Style>(o.style)) {
        b.styles = {*style};
    } else {
        throw UsageError("unknown --style '" + o.style + "': expected " + enumNameList<Style>() + " or both");
    }
    for (const std::string& s : o.sizes.empty() ? std::vector<std::string>{"640x480", "1024x768", "1440x1050", "1920x1080"}
                                                : o.sizes)
        b.sizes.push_back(parseSize(s));
    if (o.frames < 1) throw UsageError("invalid --frames " + std::to_string(o.frames) + ": must be at least 1");
    if (o.warmup < 0) throw UsageError("invalid --warmup " + std::to_string(o.warmup) + ": must be at least 0");
    if (o.peerFrames < 1) throw UsageError("invalid --peer-frames " + std::to_string(o.peerFrames) + ": must be at least 1");
    if (o.peers != "on" && o.peers != "off") throw UsageError("invalid --peers '" + o.peers + "': expected on or off");
    b.peers = o.peers == "on";
    b.frames = o.frames;
    b.warmup = o.warmup;
    b.peerFrames = o.peerFrames;
    b.curly = presetParams("default");
    b.impressionist = presetParams("impressionist");
    if (!o.config.empty()) {
        b.curly = loadConfigFile(o.config, b.curly);
        b.impressionist = loadConfigFile(o.config, b.impressionist);
    }
    std::error_code ec;
    // Every input form paint takes (image, video, pattern, folder), checked by the one reader before
    // the long work, with its errors.
    const FrameRange range = o.range.empty() ? FrameRange{} : parseFrameRange(o.range);
    checkRangeInClip(range, FrameSource::open(o.input)->info().frameCount, o.input);
    b.clips.push_back({fs::path(o.input).filename().string(), o.input, "", true, range});
    if (!o.knownMotion.empty()) {
        if (!fs::exists(o.knownMotion, ec)) throw Error("cannot read '" + o.knownMotion + "': no such file");
        // The peers' figures come from the real clip; on this one they would double the (long) G'MIC time.
        b.clips.push_back({"known motion over " + fs::path(o.knownMotion).filename().string(), "", o.knownMotion, false});
    }
    if (!o.json.empty()) checkWritableTarget(o.json);
    if (!o.svg.empty()) checkWritableTarget(o.svg);
    const fs::path work = fs::temp_directory_path() / ("impasto_bench_" + std::to_string(::getpid()));
    fs::create_directories(work);
    b.workDir = work.string();
    b.cpuThreads = cpuThreadsFromEnvironment();

    const gpu::ContextOptions co = contextOptionsFromEnvironment(o.device);
    gpu::Context ctx(co);
    std::vector<BenchRun> runs;
    try {
        runs = impasto::runBench(ctx, b, [&](const std::string& what) {
            if (!o.quiet) std::fprintf(stderr, "impasto bench: %s\n", what.c_str());
        });
    } catch (...) {
        fs::remove_all(work, ec);
        throw;
    }
    fs::remove_all(work, ec);

    std::printf("device: %s (%s)\n%s", ctx.deviceName().c_str(), ctx.driverDescription().c_str(),
                benchTable(runs).c_str());
    if (!o.json.empty()) writeTextAtomic(o.json, benchJson(ctx, runs).dump(2) + "\n");
    if (!o.svg.empty())
        for (const auto& [size, svg] : benchCharts(runs, ctx.deviceName())) writeTextAtomic(chartPath(o.svg, size), svg);
    return 0;
}

}  // namespace impasto::cli
