#include "cli/eval_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <system_error>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "eval/debug_views.hpp"
#include "eval/error_causes.hpp"
#include "eval/stroke_stats.hpp"
#include "eval/temporal_error.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_range.hpp"
#include "io/frame_source.hpp"
#include "io/stroke_dump.hpp"

namespace impasto::cli {
namespace {

namespace fs = std::filesystem;

std::string sizeText(const cv::Size& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

void checkJsonPath(const std::string& path) {
    if (path.empty()) return;
    std::error_code ec;
    const fs::path dir = fs::path(path).parent_path();
    if (!dir.empty() && !fs::is_directory(dir, ec))
        throw Error("cannot write '" + path + "': folder '" + dir.string() + "' does not exist");
    if (fs::is_directory(path, ec)) throw Error("cannot write '" + path + "': it is an existing folder");
}

// Painting with --size changes the frame size, and video encoders drop an odd last row or column; the
// input is brought to the output's size so the flow and the masks line up with what was painted.
cv::Mat matchOutputSize(const cv::Mat& input, cv::Size outputSize) {
    if (input.size() == outputSize) return input;
    const int dw = input.cols - outputSize.width, dh = input.rows - outputSize.height;
    if (dw >= 0 && dw <= 1 && dh >= 0 && dh <= 1) return input(cv::Rect({0, 0}, outputSize)).clone();
    cv::Mat resized;
    cv::resize(input, resized, outputSize, 0, 0,
               outputSize.area() < input.size().area() ? cv::INTER_AREA : cv::INTER_LINEAR);
    return resized;
}

struct Comparison {
    TemporalError temporal;
    std::optional<ErrorCauses> causes;  // --explain
    cv::Size inputSize, outputSize;
    std::optional<int> leftOver;  // frames one side still had when the other ended (known counts only)
    int firstFrame = 0;           // --range's start: the per-frame figures' indices are the clip's
};

Comparison compareClips(const EvalOptions& o) {
    auto input = FrameSource::open(o.input);
    auto output = FrameSource::open(o.output);
    Comparison c;
    const VideoInfo in = input->info(), out = output->info();
    c.inputSize = {in.width, in.height};
    c.outputSize = {out.width, out.height};
    const FrameRange range = o.range.empty() ? FrameRange{} : parseFrameRange(o.range);
    checkRangeInClip(range, in.frameCount, o.input);
    checkRangeInClip(range, out.frameCount, o.output);
    skipTo(*input, range.begin);
    skipTo(*output, range.begin);
    c.firstFrame = range.begin;
    const int limit = o.frames > 0 ? o.frames : std::max(0, range.length(-1));  // 0 = to the end
    TemporalErrorMeter meter;
    ErrorCauseMeter causes;
    std::vector<StrokeShape> previous, current;
    bool explaining = !o.explain.empty();
    cv::Mat a, b;
    for (int i = 0; limit == 0 || i < limit; ++i) {
        if (!input->read(a) || !output->read(b)) break;
        meter.add(matchOutputSize(a, c.outputSize), b);
        const std::string shapes = explaining ? strokeShapesPath(o.strokes, i) : "";
        explaining = explaining && fs::exists(shapes);  // a dump shorter than the clips: explain what it covers
        if (!explaining) continue;
        current = readStrokeShapes(shapes);
        if (i > 0) {
            const cv::Mat labels = errorCauseLabels(b.size(), previous, current, meter.lastBackwardFlow());
            causes.add(meter.lastErrorMap(), meter.lastMask(), labels);
            char name[40];
            std::snprintf(name, sizeof name, "temporal_error_%05d.png", i);
            writeDebugPng(o.explain, name, drawTemporalError(b, meter.lastErrorMap(), labels));
        }
        previous = std::move(current);
    }
    c.temporal = meter.result();
    if (!o.explain.empty()) c.causes = causes.result();
    if (range.whole() && in.frameCount > 0 && out.frameCount > 0 && in.frameCount != out.frameCount &&
        (o.frames <= 0 || std::min(in.frameCount, out.frameCount) < o.frames))
        c.leftOver = std::abs(in.frameCount - out.frameCount);
    return c;
}

std::optional<double> ratioOf(const TemporalError& t) {
    if (t.inputFloor <= 0) return std::nullopt;
    return t.error / t.inputFloor;
}

void printReport(const EvalOptions& o, const Comparison& c, const std::optional<StrokeStats>& strokes) {
    const TemporalError& t = c.temporal;
    std::printf("input: %s (%s)\n", o.input.c_str(), sizeText(c.inputSize).c_str());
    std::printf("output: %s (%s)\n", o.output.c_str(), sizeText(c.outputSize).c_str());
    std::printf("frames compared: %d\n", t.frames);
    std::printf("temporal warping error: %.6f\n", t.error);
    std::printf("input floor: %.6f\n", t.inputFloor);
    if (const auto r = ratioOf(t))
        std::printf("error / floor: %.3f\n", *r);
    else
        std::printf("error / floor: n/a (the input's floor is 0)\n");
    std::printf("pixels kept by the occlusion mask: %.1f%%\n", 100.0 * t.validShare);
    if (strokes) {
        std::printf("stroke frames: %zu\n", strokes->frames.size());
        std::printf("strokes per frame: %.1f\n", strokes->meanStrokes);
        std::printf("stroke survival: mean %.4f, min %.4f\n", strokes->meanSurvival, strokes->minSurvival);
        std::printf("births per frame: %.2f\n", strokes->meanBirths);
        std::printf("deaths per frame: %.2f\n", strokes->meanDeaths);
    }
    if (c.causes) {
        const ErrorCauses& e = *c.causes;
        std::printf("where the error comes from (%d frames; part of E, x the floor, share of the pixels):\n", e.frames);
        for (size_t k = 0; k < kErrorCauseCount; ++k)
            std::printf("  %-12s %9.6f %8.2fx %6.2f%%\n", toString(ErrorCause(k)), e.error[k],
                        t.inputFloor > 0 ? e.error[k] / t.inputFloor : 0.0, 100.0 * e.pixelShare[k]);
        std::printf("worst 5%% of the pixels hold %.1f%% of the error\n", 100.0 * e.worstFivePercentShare);
    }
}

nlohmann::json reportJson(const EvalOptions& o, const Comparison& c, const std::optional<StrokeStats>& strokes) {
    const TemporalError& t = c.temporal;
    nlohmann::json j;
    j["input"] = o.input;
    j["output"] = o.output;
    j["input_size"] = {c.inputSize.width, c.inputSize.height};
    j["output_size"] = {c.outputSize.width, c.outputSize.height};
    j["frames"] = t.frames;
    j["temporal_warping_error"] = t.error;
    j["input_floor"] = t.inputFloor;
    const auto r = ratioOf(t);
    j["error_over_floor"] = r ? nlohmann::json(*r) : nlohmann::json(nullptr);
    j["valid_share"] = t.validShare;
    nlohmann::json perFrame = nlohmann::json::array();
    for (size_t i = 0; i < t.perFrame.size(); ++i)
        perFrame.push_back({{"index", c.firstFrame + int(i) + 1}, {"error", t.perFrame[i]}, {"floor", t.perFrameFloor[i]}});
    j["per_frame"] = perFrame;
    if (strokes) {
        nlohmann::json s;
        s["frames"] = strokes->frames.size();
        s["mean_strokes"] = strokes->meanStrokes;
        s["mean_survival"] = strokes->meanSurvival;
        s["min_survival"] = strokes->minSurvival;
        s["mean_births"] = strokes->meanBirths;
        s["mean_deaths"] = strokes->meanDeaths;
        nlohmann::json frames = nlohmann::json::array();
        for (size_t i = 0; i < strokes->frames.size(); ++i) {
            const auto& f = strokes->frames[i];
            frames.push_back({{"index", i}, {"strokes", f.strokes}, {"births", f.births}, {"deaths", f.deaths},
                              {"survival", f.survival}});
        }
        s["per_frame"] = frames;
        j["strokes"] = s;
    }
    if (c.causes) {
        const ErrorCauses& e = *c.causes;
        nlohmann::json causes = nlohmann::json::object();
        for (size_t k = 0; k < kErrorCauseCount; ++k) {
            nlohmann::json perFrame = nlohmann::json::array();
            for (const auto& f : e.perFrame) perFrame.push_back(f[k]);
            causes[toString(ErrorCause(k))] = {
                {"error", e.error[k]}, {"pixel_share", e.pixelShare[k]}, {"per_frame", perFrame}};
        }
        j["explain"] = {{"frames", e.frames}, {"worst_5_percent_share", e.worstFivePercentShare}, {"causes", causes}};
    }
    return j;
}

}  // namespace

void addEvalCommand(CLI::App& app, EvalOptions& o) {
    CLI::App* cmd = app.add_subcommand("eval", "Measure the temporal coherence of a painted clip against its input");
    cmd->add_option("INPUT", o.input, "The clip that was painted (video, image pattern, folder or image)")->required();
    cmd->add_option("OUTPUT", o.output, "The painted clip")->required();
    cmd->add_option("--strokes", o.strokes, "A --dump-strokes folder: adds stroke survival, births and deaths");
    cmd->add_option("--explain", o.explain,
                    "With --strokes of a curly painting: charge the error to what happened to the strokes, and "
                    "write DIR/temporal_error_00001.png ... (the error in the colour of its cause)");
    cmd->add_option("--frames", o.frames, "Compare only the first N frames");
    cmd->add_option("--range", o.range, "A:B compares frames [A, B) of both clips (from 0; A: to the end)");
    cmd->add_option("--json", o.json, "Also write the results to FILE as JSON");
}

int runEval(const EvalOptions& o) {
    if (o.frames < 0) throw UsageError("invalid --frames " + std::to_string(o.frames) + ": must be 0 or more");
    checkJsonPath(o.json);
    if (!o.range.empty() && o.frames > 0)
        throw UsageError("--frames and --range cannot be combined: --range A:B compares B - A frames");
    if (!o.range.empty() && !o.strokes.empty())
        throw UsageError("--range cannot be combined with --strokes: the stroke statistics cover the whole dump");
    // The dump is quick to read and the clips are slow to compare: its errors come first.
    std::optional<StrokeStats> strokes;
    if (!o.strokes.empty()) strokes = readStrokeStats(o.strokes, o.frames);
    if (!o.explain.empty()) {
        if (o.strokes.empty()) throw UsageError("--explain needs --strokes: the --dump-strokes folder of the painting");
        if (!fs::exists(strokeShapesPath(o.strokes, 0)))
            throw Error("cannot explain: '" + o.strokes + "' holds no shapes_00000.csv (only curly paintings dump "
                        "their shapes)");
        prepareOutputFolder(o.explain, "--explain");
    }

    const Comparison c = compareClips(o);
    if (c.inputSize != c.outputSize)
        std::fprintf(stderr, "impasto: note: the input is %s and the output %s; the input was fitted to the output\n",
                     sizeText(c.inputSize).c_str(), sizeText(c.outputSize).c_str());
    if (c.leftOver)
        std::fprintf(stderr, "impasto: note: the clips differ in length by %d frames; compared the first %d\n",
                     *c.leftOver, c.temporal.frames);
    if (c.temporal.frames < 2)
        std::fprintf(stderr, "impasto: note: fewer than two frames, so there is no motion to measure\n");
    printReport(o, c, strokes);
    if (!o.json.empty()) writeTextAtomic(o.json, reportJson(o, c, strokes).dump(2) + "\n");
    return 0;
}

}  // namespace impasto::cli
