#include "cli/paint_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <memory>
#include <system_error>

#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "edge/environment.hpp"
#include "cli/progress.hpp"
#include "cli/size_option.hpp"
#include "cli/stroke_outputs.hpp"
#include "config/config.hpp"
#include "config/enum_names.hpp"
#include "eval/debug_views.hpp"
#include "frame/frame_painter.hpp"
#include "gpu/context.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_fit.hpp"
#include "io/brush_files.hpp"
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
    if (!o.brushDir.empty()) p.curly.userBrushes = readBrushDir(o.brushDir);
    // A brush name that is not in the folder is a typo to catch before the long work.
    for (const LayerParams& layer : p.curly.layers) brushChoice(layer.brushes, p.curly, ("layer '" + layer.name + "'").c_str());
    brushChoice(p.impressionist.brushes, p.curly, "impressionist.brushes");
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
    checkStrokeOutputs(o, kind == OutputKind::Clip);
    return kind;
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
    cmd.add_option("--brush-dir", o.brushDir,
                   "The artist's brushes: DIR/NAME_alpha.png + NAME_height.png (grey, the stroke along x) and/or "
                   "NAME.png (RGBA, colour x stroke colour); a layer's \"brushes\" key picks among them");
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
    if (!o.brushDir.empty()) add("--brush-dir", fs::absolute(o.brushDir).string());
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
    addStrokeOutputOptions(*cmd, o);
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
                "  impasto config --preset fine > mine.json               (then --config mine.json)\n"
                "  impasto paint photo.jpg painted.png --brush-dir bench/brushes  (the artist's brushes)\n"
                "  impasto paint photo.jpg painted.png --svg strokes.svg  (every stroke as a vector path too)\n"
                "  impasto paint photo.jpg painted.png --timelapse making.mp4 --timelapse-seconds 6");
}

namespace {

// What the options ask for, checked before anything is opened, so that a typo costs nothing.
struct PaintPlan {
    PaintParams params;
    FrameRange range;
    int first = 0;  // the first input frame painted: the range's start, less the overlap
    std::optional<cv::Size> size;
    OutputKind outputKind = OutputKind::Image;
};

PaintPlan planPaint(const PaintOptions& o) {
    PaintPlan plan;
    plan.params = resolveParams(o);
    if (o.frames < 0) throw UsageError("invalid --frames " + std::to_string(o.frames) + ": must be 0 or more");
    if (!o.range.empty()) plan.range = parseFrameRange(o.range);
    if (o.overlap < 0) throw UsageError("invalid --overlap " + std::to_string(o.overlap) + ": must be 0 or more");
    if (o.overlap > 0 && o.range.empty())
        throw UsageError("--overlap needs --range: it is how many frames before the range's start are painted first");
    if (o.frames > 0 && !o.range.empty())
        throw UsageError("--frames and --range cannot be combined: --range A:B paints B - A frames");
    // The frames before the range that settle the strokes (--overlap) are painted and written too.
    plan.first = std::max(0, plan.range.begin - o.overlap);
    if (!o.size.empty()) plan.size = parseSize(o.size);
    std::error_code ec;
    if (!fs::exists(o.input, ec) && !isSequencePattern(o.input))
        throw Error("cannot read '" + o.input + "': no such file");
    plan.outputKind = checkOutputs(o);
    return plan;
}

// One `impasto paint`: the input, the device, the painter and the output opened in that order, then
// the frames painted, then the output finished and the run's outcome reported.
class PaintRun {
public:
    PaintRun(const PaintOptions& o, PaintPlan plan);
    void paintFrames();
    // Exit code 0, or an Error that says what was kept.
    int finish();

private:
    bool readFrame();
    // Paints a frame, or keeps what was painted when the painter fails mid-clip: false then.
    bool paintNext(const cv::Mat& rgb, bool overlapped, std::optional<FrameResult>& done);
    void keep(const cv::Mat& rgb, const FrameResult& result);

    const PaintOptions& o_;
    const PaintPlan plan_;
    StrokeOutputs strokeOutputs_;
    std::unique_ptr<FrameSource> source_;
    VideoInfo info_;
    int frameLimit_ = 0;  // how many frames to paint: 0 = to the end of the clip
    int total_ = 0;       // for the progress: 0 = unknown
    cv::Size frameSize_;
    std::optional<gpu::Context> ctx_;
    std::unique_ptr<FramePainter> painter_;
    std::unique_ptr<FrameSink> sink_;
    TimingReport report_;
    bool wide_ = false;  // painted at the input's depth (FrameDepth::Wide)

    cv::Mat frame_, previous_, still_;
    int submitted_ = 0;  // frames handed to the painter
    int painted_ = 0;    // frames whose paintings are kept
    size_t strokesLast_ = 0;
    double totalMs_ = 0;
    // A frame of an image sequence or folder that cannot be read, or is another size, throws from read().
    // Once frames are painted, that is a clip breaking off mid-way like a damaged video: keep what was
    // painted (finish the output) and then report the error with the count, instead of losing it all.
    std::string brokeOff_;
};

PaintRun::PaintRun(const PaintOptions& o, PaintPlan plan)
    : o_(o), plan_(std::move(plan)), strokeOutputs_(o, plan_.params) {
    source_ = FrameSource::open(o.input);
    info_ = source_->info();
    checkRangeInClip(plan_.range, info_.frameCount, o.input);
    frameLimit_ = o.frames > 0 ? o.frames : plan_.range.end >= 0 ? plan_.range.end - plan_.first : 0;
    total_ = info_.frameCount > 0 ? info_.frameCount - plan_.first : 0;
    if (frameLimit_ > 0) total_ = total_ > 0 ? std::min(total_, frameLimit_) : frameLimit_;
    if (plan_.outputKind == OutputKind::Image && total_ != 1)
        throw UsageError("output '" + o.output + "' is one image but '" + o.input +
                         "' has several frames: write a video (.mp4) or a pattern (f_%05d.png), or use --frames 1");
    frameSize_ = plan_.size ? *plan_.size : cv::Size(info_.width, info_.height);

    ctx_.emplace(contextOptionsFromEnvironment(o.device));
    const uint32_t limit = ctx_->properties().limits.maxImageDimension2D;
    if (uint32_t(frameSize_.width) > limit || uint32_t(frameSize_.height) > limit)
        throw Error("'" + o.input + "' is " + std::to_string(frameSize_.width) + "x" +
                    std::to_string(frameSize_.height) + ", beyond the device's maxImageDimension2D of " +
                    std::to_string(limit) + ": use --size to paint it smaller");
    // A still or sequence of more than 8 bits (16-bit PNG or TIFF, half or float EXR) is painted at its
    // depth when the output's format holds more than 8 (PNG, TIFF: 16-bit; EXR: half); else at 8 bits.
    wide_ = wideOutputDepth(o.output) != ImageDepth::Eight && source_->readAtFullDepth();
    painter_ = makeFramePainter(*ctx_, uint32_t(frameSize_.width), uint32_t(frameSize_.height), plan_.params,
                                cpuThreadsFromEnvironment(), wide_ ? FrameDepth::Wide : FrameDepth::Eight);
    if (plan_.outputKind == OutputKind::Clip) {
        VideoInfo outInfo = info_;
        outInfo.width = frameSize_.width;
        outInfo.height = frameSize_.height;
        sink_ = FrameSink::create(o.output, outInfo, isVideoPath(o.input) ? o.input : "", plan_.first);
    }
    // After the device and the output are known to work, since a video decodes the frames it skips.
    skipTo(*source_, plan_.first);
    report_ = {ctx_->deviceName(), ctx_->driverDescription(), enumName(plan_.params.style), frameSize_.width,
               frameSize_.height, {}};
}

bool PaintRun::readFrame() {
    try {
        return source_->read(frame_);
    } catch (const Error& e) {
        if (submitted_ == 0 || !sink_ || e.exitCode() != 1) throw;
        brokeOff_ = e.what();
        return false;
    }
}

bool PaintRun::paintNext(const cv::Mat& rgb, bool overlapped, std::optional<FrameResult>& done) {
    try {
        if (!overlapped) done = painter_->paint(rgb);
        else if (!rgb.empty()) done = painter_->paintOverlapped(rgb);
        else done = painter_->finishOverlapped();
        return true;
    } catch (const Error& e) {
        // A fault mid-clip (a lost device, out of memory) keeps the frames painted so far, like a clip
        // that breaks off.
        if (painted_ == 0 || !sink_ || e.exitCode() != 1) throw;
        brokeOff_ = e.what();
        return false;
    }
}

void PaintRun::paintFrames() {
    Progress progress(!o_.quiet && (o_.progress || ::isatty(STDERR_FILENO)), total_);
    // A clip paints each frame while the CPU makes the next one's strokes; a still has nothing to
    // overlap, and a wide painting is a still or an image sequence.
    const bool overlapped = sink_ && !wide_;
    std::deque<cv::Mat> waiting;  // the frames (8-bit, for the debug views) whose paintings are not back
    auto keepOldest = [&](const FrameResult& result) {
        keep(waiting.front(), result);
        previous_ = waiting.front();
        waiting.pop_front();
        progress.frame(++painted_);
    };
    std::optional<FrameResult> done;
    bool faulted = false;
    while ((frameLimit_ == 0 || submitted_ < frameLimit_) && readFrame()) {
        const cv::Mat rgb = fittedFrame(frame_, plan_.size);
        if (!paintNext(rgb, overlapped, done)) {
            faulted = true;
            break;
        }
        ++submitted_;
        cv::Mat rgb8 = rgb;
        if (wide_) rgb.convertTo(rgb8, CV_8U);
        // Overlapped, the source may read its next frame into the same pixels before this one's
        // painting is back; otherwise it is kept below, before the next read.
        waiting.push_back(overlapped && rgb8.data == frame_.data ? rgb8.clone() : rgb8);
        if (done) keepOldest(*done);
    }
    if (overlapped && !faulted && submitted_ > painted_ && paintNext(cv::Mat(), true, done) && done) keepOldest(*done);
    progress.done();
}

// The frame's painting and what the options ask to keep of it.
void PaintRun::keep(const cv::Mat& rgb, const FrameResult& result) {
    const size_t strokeCount = result.strokeCount();
    cv::Mat out;
    cv::cvtColor(result.painting, out, cv::COLOR_RGBA2RGB);
    if (sink_) sink_->write(out);
    else still_ = out;
    const int index = plan_.first + painted_;
    if (!o_.dumpStrokes.empty()) {
        if (result.impressionist) writeStrokeDump(o_.dumpStrokes, index, *result.impressionist);
        else writeStrokeDump(o_.dumpStrokes, index, result.strokes);
    }
    if (!o_.timings.empty())
        report_.frames.push_back({result.index, strokeCount, result.plan.strokesPerLayer, result.quadsPerLayer,
                                  stageTimesByName(result.stagesMs), result.passesMs, result.totalMs});
    if (!o_.debugDir.empty() && plan_.params.style == Style::Curly) writeDebugViews(o_.debugDir, rgb, previous_, result);
    if (!o_.debugDir.empty() && plan_.params.style == Style::Impressionist)
        writeImpressionistDebugViews(o_.debugDir, rgb, result, plan_.params.impressionist);
    strokeOutputs_.frame(index, rgb, result);
    strokesLast_ = strokeCount;
    totalMs_ += result.totalMs;
}

int PaintRun::finish() {
    // What was painted is kept even when the input broke off: a valid, shorter file.
    if (sink_) sink_->finish();
    else if (wide_) writeWideImageAtomic(o_.output, still_);
    else writeImageAtomic(o_.output, still_);
    strokeOutputs_.finish(*painter_, still_, painted_);
    if (!o_.timings.empty()) writeTimingsJson(o_.timings, report_);
    if (!o_.quiet && sink_ && !sink_->warning().empty())
        std::fprintf(stderr, "impasto: warning: %s\n", sink_->warning().c_str());
    const std::string wrote = "; wrote the " + plural(painted_, "painted frame") + " to '" + o_.output + "'";
    if (!brokeOff_.empty()) throw Error(brokeOff_ + wrote);
    // Judged by what the decoder said and by the video stream's own count, never by a container's estimate.
    const bool readToTheEnd = frameLimit_ == 0 || painted_ < frameLimit_;
    const std::string damage = source_->damage(), decoder = damage.empty() ? "" : "; FFmpeg: " + damage;
    if (plan_.range.end >= 0 && painted_ < frameLimit_)
        throw Error("'" + o_.input + "' ended after " + plural(plan_.first + painted_, "frame") +
                    ", before the end of --range " + toString(plan_.range) + decoder + wrote);
    if (readToTheEnd && source_->endedEarly())
        throw Error("'" + o_.input + "' ended after " + plural(painted_, "frame") + " of " +
                    std::to_string(info_.frameCount) + " (truncated or corrupt" + decoder + ")" + wrote);
    if (!damage.empty())
        throw Error("'" + o_.input + "' is damaged (truncated or corrupt; FFmpeg: " + damage + "); wrote the " +
                    plural(painted_, "painted frame") + ", as FFmpeg decoded them, to '" + o_.output + "'");
    if (!o_.quiet)
        std::fprintf(stderr, "impasto: painted '%s' -> '%s': %s at %dx%d, %zu strokes in the last, %.0f ms per frame on %s\n",
                     o_.input.c_str(), o_.output.c_str(), plural(painted_, "frame").c_str(), frameSize_.width,
                     frameSize_.height, strokesLast_, painted_ ? totalMs_ / painted_ : 0.0, ctx_->deviceName().c_str());
    return 0;
}

}  // namespace

int runPaint(const PaintOptions& o) {
    PaintRun run(o, planPaint(o));
    run.paintFrames();
    return run.finish();
}

}  // namespace impasto::cli
