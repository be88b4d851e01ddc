#include "cli/paint_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <system_error>

#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "edge/environment.hpp"
#include "cli/progress.hpp"
#include "cli/size_option.hpp"
#include "config/config.hpp"
#include "config/enum_names.hpp"
#include "eval/debug_views.hpp"
#include "frame/frame_painter.hpp"
#include "gpu/context.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_range.hpp"
#include "io/image_io.hpp"
#include "io/stroke_dump.hpp"
#include "io/timings_json.hpp"
#include "io/video_io.hpp"
#include "strokes/anchor_warp.hpp"
#include "strokes/impressionist_clipping.hpp"

namespace impasto::cli {

namespace fs = std::filesystem;

PaintParams resolveParams(const PaintOptions& o) {
    PaintParams p = presetParams(o.preset);
    if (!o.config.empty()) p = loadConfigFile(o.config, p);
    if (o.seed) p.seed = *o.seed;
    if (o.canvas) p.canvas = parseHexColour(*o.canvas);
    if (o.style) {
        const std::optional<Style> style = enumFromName<Style>(*o.style);
        if (!style)
            throw UsageError("unknown --style '" + *o.style + "': expected " + enumNameList<Style>(", ", " or "));
        p.style = *style;
    }
    if (o.coherence != "on" && o.coherence != "off")
        throw UsageError("invalid --coherence '" + o.coherence + "': expected on or off");
    p.coherence.enabled = o.coherence == "on";
    if (o.tracker) {
        const std::optional<TrackerKind> kind = enumFromName<TrackerKind>(*o.tracker);
        if (!kind)
            throw UsageError("unknown --tracker '" + *o.tracker + "': expected " +
                             enumNameList<TrackerKind>(", ", " or "));
        p.tracker.kind = *kind;
    }
    if (o.boil) {
        if (!(*o.boil >= 0.f && *o.boil <= 100.f)) throw UsageError("invalid --boil: expected pixels in [0, 100]");
        p.coherence.boilPx = *o.boil;
    }
    if (p.curly.layers.empty()) throw UsageError("the parameters define no painting layers");
    return p;
}

namespace {

enum class OutputKind { Image, Clip };

OutputKind checkOutputs(const PaintOptions& o) {
    std::error_code ec;
    if (fs::exists(o.output, ec) && fs::equivalent(o.input, o.output, ec))
        throw UsageError("output '" + o.output + "' is the input: choose another output name");
    OutputKind kind = isVideoPath(o.output) || isSequencePattern(o.output) ? OutputKind::Clip : OutputKind::Image;
    if (kind == OutputKind::Clip)
        checkVideoOutputPath(o.output);
    else
        checkImageOutputPath(o.output);
    if (!o.timings.empty()) {
        fs::path dir = fs::path(o.timings).parent_path();
        if (!dir.empty() && !fs::is_directory(dir, ec))
            throw Error("cannot write timings '" + o.timings + "': folder '" + dir.string() + "' does not exist");
    }
    if (!o.dumpStrokes.empty()) prepareOutputFolder(o.dumpStrokes, "--dump-strokes");
    return kind;
}

cv::Mat fitted(const cv::Mat& rgb, std::optional<cv::Size> size) {
    if (!size || rgb.size() == *size) return rgb;
    cv::Mat resized;
    cv::resize(rgb, resized, *size, 0, 0, size->area() < rgb.size().area() ? cv::INTER_AREA : cv::INTER_CUBIC);
    return resized;
}

// The still views of one frame (Chen 2011 Fig. 4 and 9, the detail classes), and for the second frame
// of a clip the feature matches (Fig. 6) and the anchors before and after warping.
void writeDebugViews(const std::string& dir, const cv::Mat& rgb, const cv::Mat& previousRgb, const FrameResult& r) {
    if (r.index == 0) {
        writeDebugPng(dir, "tensor_field", drawTensorField(rgb, r.field, 0, 12.f));
        writeDebugPng(dir, "skeletons", drawStrokeSkeletons(rgb.size(), r.strokes, -1));
        for (size_t l = 0; l < r.detail.size(); ++l) {
            writeDebugPng(dir, "skeletons_layer" + std::to_string(l), drawStrokeSkeletons(rgb.size(), r.strokes, int(l)));
            writeDebugPng(dir, "detail_layer" + std::to_string(l), drawDetailClasses(rgb, r.detail[l]));
        }
    } else if (r.index == 1) {
        writeDebugPng(dir, "matches", drawFeatureMatches(previousRgb, rgb, r.featureMatches));
        writeDebugPng(dir, "anchors_warped", drawAnchorWarp(rgb, r.anchorsBefore, r.anchorsAfter));
        writeDebugPng(dir, "warp_mesh", drawWarpMesh(rgb, warpMesh(r.warpedPoints, r.featureMatches)));
    }
}

// Litwinowicz 1997 Fig. 1-2 on the first frame: the edge image strokes are clipped against, a sparse
// subset of the strokes unclipped and clipped, and the orientation field they follow.
void writeImpressionistDebugViews(const std::string& dir, const cv::Mat& rgb, const FrameResult& r,
                                  const ImpressionistParams& p) {
    if (r.index != 0) return;
    writeDebugPng(dir, "edges", drawEdgeMagnitude(clippingMagnitude(impressionistIntensity(rgb), p.clipBlurSigma)));
    if (!r.impressionist) throw Error("internal error: an impressionist frame without its strokes");
    writeDebugPng(dir, "strokes_unclipped", drawImpressionistStrokes(rgb, *r.impressionist, false, 24));
    writeDebugPng(dir, "strokes_clipped", drawImpressionistStrokes(rgb, *r.impressionist, true, 24));
    writeDebugPng(dir, "orientation_field", drawImpressionistHeadings(rgb, *r.impressionist, 40));
}

std::string plural(int n, const char* what) { return std::to_string(n) + " " + what + (n == 1 ? "" : "s"); }

}  // namespace

void addLookOptions(CLI::App& cmd, PaintOptions& o) {
    std::string presets;
    for (auto& n : presetNames()) presets += (presets.empty() ? "" : ", ") + n;
    cmd.add_option("--style", o.style, "curly (Chen 2011, the default) or impressionist (Litwinowicz 1997)");
    cmd.add_option("--seed", o.seed, "Random seed: same input + seed + device gives identical output");
    cmd.add_option("--size", o.size, "Resize the input to WxH first, e.g. 1024x768");
    cmd.add_option("--canvas", o.canvas, "Canvas colour under the strokes, #RRGGBB (default #FFFFFF)");
    cmd.add_option("--coherence", o.coherence, "on|off: off paints every frame from scratch (the flickering baseline)")
        ->capture_default_str();
    cmd.add_option("--tracker", o.tracker,
                   "Feature tracker for coherence: klt (default, fast) or sift. Curly: what the anchors ride on; "
                   "impressionist: what measures the motion the whole frame shares");
    cmd.add_option("--boil", o.boil,
                   "Deliberate hand-made jitter of the strokes, in pixels (default 0 = steady); both styles");
    cmd.add_option("--preset", o.preset, "Named parameter set: " + presets)->capture_default_str();
    cmd.add_option("--config", o.config, "JSON parameter file (see `impasto config`); overrides the preset");
}

std::vector<std::string> lookArguments(const PaintOptions& o) {
    std::vector<std::string> args;
    auto add = [&](const char* option, const std::string& value) {
        args.push_back(option);
        args.push_back(value);
    };
    if (o.style) add("--style", *o.style);
    if (o.seed) add("--seed", std::to_string(*o.seed));
    if (!o.size.empty()) add("--size", o.size);
    if (o.canvas) add("--canvas", *o.canvas);
    add("--coherence", o.coherence);
    if (o.tracker) add("--tracker", *o.tracker);
    if (o.boil) {
        char text[32];
        std::snprintf(text, sizeof text, "%.9g", double(*o.boil));
        add("--boil", text);
    }
    add("--preset", o.preset);
    if (!o.config.empty()) add("--config", fs::absolute(o.config).string());
    return args;
}

void addPaintCommand(CLI::App& app, PaintOptions& o) {
    CLI::App* cmd = app.add_subcommand("paint", "Paint an image or a video with brush strokes");
    cmd->add_option("INPUT", o.input,
                    "Image (png jpg tif exr ...), video (mp4 avi mkv mov ...), pattern (f_%05d.png) or folder")
        ->required();
    cmd->add_option("OUTPUT", o.output, "Image, video or pattern to write; the kind follows the extension")
        ->required();
    addLookOptions(*cmd, o);
    cmd->add_option("--frames", o.frames, "Stop after N frames (0 = all)");
    cmd->add_option("--range", o.range,
                    "A:B paints input frames [A, B) (from 0; A: to the end); a pattern's files keep the frames' "
                    "numbers in the whole clip");
    cmd->add_option("--overlap", o.overlap,
                    "With --range: start W frames before A and write them too, so that `impasto join` can "
                    "dissolve from the chunk before")
        ->capture_default_str();
    cmd->add_option("--dump-strokes", o.dumpStrokes, "Write DIR/strokes_00000.csv (id,layer,x,y) per frame");
    cmd->add_option("--timings", o.timings, "Write per-frame, per-stage milliseconds to FILE.json");
    cmd->add_option("--debug-dir", o.debugDir,
                    "Write PNGs. Curly: tensor field, stroke skeletons, detail classes; feature matches and warped "
                    "anchors. Impressionist: edges, strokes unclipped and clipped, orientation field");
    cmd->add_option("--device", o.device, "Vulkan device: index or part of its name (default: the best GPU)");
    cmd->add_flag("--progress", o.progress, "Show progress even when stderr is not a terminal");
    cmd->add_flag("--quiet,-q", o.quiet, "No progress and no summary on stderr");
    cmd->footer("\nExamples:\n"
                "  impasto paint photo.jpg painted.png\n"
                "  impasto paint photo.jpg painted.png --size 1024x768 --preset bold --seed 7\n"
                "  impasto paint scan16.png painted.png  (a still or sequence of more than 8 bits, 16-bit\n"
                "                                         PNG/TIFF or EXR, is painted at its depth into\n"
                "                                         .png/.tif as 16 bits or .exr as half floats, HDR\n"
                "                                         kept; into a video or .jpg at 8 bits)\n"
                "  impasto paint clip.mp4 painted.mp4 --progress          (the sound track is kept)\n"
                "  impasto paint clip.mp4 'out/f_%05d.png' --coherence off (the flickering baseline)\n"
                "  impasto paint clip.mp4 'c2/f_%06d.png' --range 96:144 --overlap 16 (a chunk; see impasto join)\n"
                "  impasto config --preset fine > mine.json               (then --config mine.json)");
}

int runPaint(const PaintOptions& o) {
    // Everything that can be checked is checked before the long work, so a typo costs nothing.
    PaintParams params = resolveParams(o);
    if (o.frames < 0) throw UsageError("invalid --frames " + std::to_string(o.frames) + ": must be 0 or more");
    const FrameRange range = o.range.empty() ? FrameRange{} : parseFrameRange(o.range);
    if (o.overlap < 0) throw UsageError("invalid --overlap " + std::to_string(o.overlap) + ": must be 0 or more");
    if (o.overlap > 0 && o.range.empty())
        throw UsageError("--overlap needs --range: it is how many frames before the range's start are painted first");
    if (o.frames > 0 && !o.range.empty())
        throw UsageError("--frames and --range cannot be combined: --range A:B paints B - A frames");
    // The frames before the range that settle the strokes (--overlap) are painted and written too.
    const int first = std::max(0, range.begin - o.overlap);
    std::optional<cv::Size> size;
    if (!o.size.empty()) size = parseSize(o.size);
    std::error_code ec;
    if (!fs::exists(o.input, ec)) {
        if (!isSequencePattern(o.input)) throw Error("cannot read '" + o.input + "': no such file");
    }
    OutputKind outputKind = checkOutputs(o);

    std::unique_ptr<FrameSource> source = FrameSource::open(o.input);
    VideoInfo info = source->info();
    checkRangeInClip(range, info.frameCount, o.input);
    // How many frames to paint: 0 = to the end of the clip.
    const int frameLimit = o.frames > 0 ? o.frames : range.end >= 0 ? range.end - first : 0;
    int total = info.frameCount > 0 ? info.frameCount - first : 0;
    if (frameLimit > 0) total = total > 0 ? std::min(total, frameLimit) : frameLimit;
    if (outputKind == OutputKind::Image && total != 1)
        throw UsageError("output '" + o.output + "' is one image but '" + o.input +
                         "' has several frames: write a video (.mp4) or a pattern (f_%05d.png), or use --frames 1");
    cv::Size frameSize = size ? *size : cv::Size(info.width, info.height);

    const gpu::ContextOptions contextOptions = contextOptionsFromEnvironment(o.device);
    gpu::Context ctx(contextOptions);
    uint32_t limit = ctx.properties().limits.maxImageDimension2D;
    if (uint32_t(frameSize.width) > limit || uint32_t(frameSize.height) > limit)
        throw Error("'" + o.input + "' is " + std::to_string(frameSize.width) + "x" + std::to_string(frameSize.height) +
                    ", beyond the device's maxImageDimension2D of " + std::to_string(limit) +
                    ": use --size to paint it smaller");

    // A still or sequence of more than 8 bits (16-bit PNG or TIFF, half or float EXR) is painted at its
    // depth when the output's format holds more than 8 (PNG, TIFF: 16-bit; EXR: half); else at 8 bits.
    const bool wide = wideOutputDepth(o.output) != ImageDepth::Eight && source->readAtFullDepth();
    std::unique_ptr<FramePainter> painter =
        makeFramePainter(ctx, uint32_t(frameSize.width), uint32_t(frameSize.height), params,
                         cpuThreadsFromEnvironment(), wide ? FrameDepth::Wide : FrameDepth::Eight);
    const char* styleName = enumName(params.style);
    std::unique_ptr<FrameSink> sink;
    if (outputKind == OutputKind::Clip) {
        VideoInfo outInfo = info;
        outInfo.width = frameSize.width;
        outInfo.height = frameSize.height;
        sink = FrameSink::create(o.output, outInfo, isVideoPath(o.input) ? o.input : "", first);
    }
    // After the device and the output are known to work, since a video decodes the frames it skips.
    skipTo(*source, first);
    TimingReport report{ctx.deviceName(), ctx.driverDescription(), styleName, frameSize.width, frameSize.height, {}};
    Progress progress(!o.quiet && (o.progress || ::isatty(STDERR_FILENO)), total);

    cv::Mat frame, previous, still;
    int painted = 0;
    size_t strokesLast = 0;
    double totalMs = 0;
    // A frame of an image sequence or folder that cannot be read, or is another size, throws from read().
    // Once frames are painted, that is a clip breaking off mid-way like a damaged video: keep what was
    // painted (finish the output) and then report the error with the count, instead of losing it all.
    std::string brokeOff;
    auto nextFrame = [&] {
        try {
            return source->read(frame);
        } catch (const Error& e) {
            if (painted == 0 || !sink || e.exitCode() != 1) throw;
            brokeOff = e.what();
            return false;
        }
    };
    while ((frameLimit == 0 || painted < frameLimit) && nextFrame()) {
        cv::Mat rgb = fitted(frame, size);
        cv::Mat rgb8 = rgb;  // what the debug views show
        if (wide) rgb.convertTo(rgb8, CV_8U);
        FrameResult result;
        try {
            result = painter->paint(rgb);
        } catch (const Error& e) {
            // A fault mid-clip (a lost device, out of memory) keeps the frames painted so far, like a clip
            // that breaks off.
            if (painted == 0 || !sink || e.exitCode() != 1) throw;
            brokeOff = e.what();
            break;
        }
        size_t strokeCount = result.strokeCount();
        cv::Mat out;
        cv::cvtColor(result.painting, out, cv::COLOR_RGBA2RGB);
        if (sink) sink->write(out);
        else still = out;
        if (!o.dumpStrokes.empty()) {
            if (result.impressionist) writeStrokeDump(o.dumpStrokes, first + painted, *result.impressionist);
            else writeStrokeDump(o.dumpStrokes, first + painted, result.strokes);
        }
        if (!o.timings.empty())
            report.frames.push_back({result.index, strokeCount, result.plan.strokesPerLayer,
                                     result.quadsPerLayer, stageTimesByName(result.stagesMs), result.passesMs, result.totalMs});
        if (!o.debugDir.empty() && params.style == Style::Curly) writeDebugViews(o.debugDir, rgb8, previous, result);
        if (!o.debugDir.empty() && params.style == Style::Impressionist)
            writeImpressionistDebugViews(o.debugDir, rgb8, result, params.impressionist);
        previous = rgb8;
        strokesLast = strokeCount;
        totalMs += result.totalMs;
        progress.frame(++painted);
    }
    progress.done();

    // What was painted is kept even when the input broke off: a valid, shorter file.
    if (sink) sink->finish();
    else if (wide) writeWideImageAtomic(o.output, still);
    else writeImageAtomic(o.output, still);
    if (!o.timings.empty()) writeTimingsJson(o.timings, report);
    if (!o.quiet && sink && !sink->warning().empty()) std::fprintf(stderr, "impasto: warning: %s\n", sink->warning().c_str());
    if (!brokeOff.empty())
        throw Error(brokeOff + "; wrote the " + plural(painted, "painted frame") + " to '" + o.output + "'");
    // Judged by what the decoder said and by the video stream's own count, never by a container's estimate.
    const bool readToTheEnd = frameLimit == 0 || painted < frameLimit;
    const std::string damage = source->damage(), decoder = damage.empty() ? "" : "; FFmpeg: " + damage;
    if (range.end >= 0 && painted < frameLimit)
        throw Error("'" + o.input + "' ended after " + plural(first + painted, "frame") + ", before the end of --range " +
                    toString(range) + decoder + "; wrote the " + plural(painted, "painted frame") + " to '" +
                    o.output + "'");
    if (readToTheEnd && source->endedEarly())
        throw Error("'" + o.input + "' ended after " + plural(painted, "frame") + " of " +
                    std::to_string(info.frameCount) + " (truncated or corrupt" + decoder + "); wrote the " +
                    plural(painted, "painted frame") + " to '" + o.output + "'");
    if (!damage.empty())
        throw Error("'" + o.input + "' is damaged (truncated or corrupt; FFmpeg: " + damage + "); wrote the " +
                    plural(painted, "painted frame") + ", as FFmpeg decoded them, to '" + o.output + "'");
    if (!o.quiet)
        std::fprintf(stderr, "impasto: painted '%s' -> '%s': %s at %dx%d, %zu strokes in the last, %.0f ms per frame on %s\n",
                     o.input.c_str(), o.output.c_str(), plural(painted, "frame").c_str(), frameSize.width,
                     frameSize.height, strokesLast, painted ? totalMs / painted : 0.0, ctx.deviceName().c_str());
    return 0;
}

}  // namespace impasto::cli
