#include "bench/bench_run.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "bench/chart_svg.hpp"
#include "config/enum_names.hpp"
#include "eval/known_motion.hpp"
#include "eval/temporal_error.hpp"
#include "frame/frame_painter.hpp"
#include "io/frame_source.hpp"
#include "io/timings_json.hpp"

namespace impasto {
namespace {

const char* styleName(Style s) { return enumName(s); }

// Whether the figures come from a real GPU: on a CPU driver the "GPU" passes share the CPU's cores.
const char* deviceTypeName(VkPhysicalDeviceType t) {
    switch (t) {
        case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete_gpu";
        case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated_gpu";
        case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual_gpu";
        case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
        default: return "other";
    }
}

// Frames a second at `ms` a frame; 0 for no time measured.
double framesPerSecond(double ms) { return ms > 0 ? 1000.0 / ms : 0.0; }

std::string sizeName(cv::Size s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

StageStats statsOf(std::vector<double> v) {
    if (v.empty()) return {};
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return {median(v), *lo, *hi};
}

// `count` frames of the clip at `size`. A video shorter than that is looped, so every size and style
// paints the same number of frames; a still or a one-frame clip repeats (a still "video").
std::vector<cv::Mat> clipFrames(const BenchClip& clip, cv::Size size, int count) {
    if (!clip.knownMotionPhoto.empty()) return makeKnownMotionClip(clip.knownMotionPhoto, size, count).frames;
    auto source = FrameSource::open(clip.path);
    checkRangeInClip(clip.range, source->info().frameCount, clip.path);
    skipTo(*source, clip.range.begin);
    const int available = clip.range.length(-1);
    cv::Mat f;
    std::vector<cv::Mat> all;
    while (int(all.size()) < count && (available < 0 || int(all.size()) < available) && source->read(f)) {
        cv::Mat g;
        cv::resize(f, g, size, 0, 0, f.cols > size.width ? cv::INTER_AREA : cv::INTER_CUBIC);
        all.push_back(g);
    }
    if (all.empty()) throw Error("bench: '" + clip.path + "' has no frames");
    std::vector<cv::Mat> frames;
    for (int i = 0; i < count; ++i) frames.push_back(all[size_t(i) % all.size()]);
    return frames;
}

size_t strokeCount(const FrameResult& r) { return r.strokeCount(); }

double warpingError(const std::vector<cv::Mat>& inputs, const std::vector<cv::Mat>& outputs, size_t from, size_t n,
                    double* floor = nullptr) {
    TemporalErrorMeter meter;
    for (size_t i = from; i < std::min(inputs.size(), from + n); ++i) meter.add(inputs[i], outputs[i]);
    const TemporalError e = meter.result();
    if (floor) *floor = e.inputFloor;
    return e.error;
}

struct PeerOutput {
    PeerResult result;
    double warpingError = 0;
};

std::vector<PeerOutput> runPeers(const std::vector<cv::Mat>& frames, const std::string& workDir) {
    std::vector<PeerOutput> out;
    for (PeerResult r : {runGmicBrushify(frames, workDir), runOilPainting(frames), runStylization(frames)}) {
        PeerOutput p;
        if (r.skipped.empty() && r.frames.size() == frames.size() && frames.size() >= 2)
            p.warpingError = warpingError(frames, r.frames, 0, frames.size());
        p.result = std::move(r);
        out.push_back(std::move(p));
    }
    return out;
}

// Paints all frames with one style; measures frames [warmup, end).
BenchRun paintRun(const gpu::Context& ctx, const BenchClip& clip, cv::Size size, Style style, const PaintParams& params,
                  size_t cpuThreads, const std::vector<cv::Mat>& frames, int warmup, std::vector<cv::Mat>& outputs,
                  std::vector<FrameTiming>& timings) {
    BenchRun run;
    run.clip = clip.name;
    run.style = styleName(style);
    run.size = size;
    PaintParams p = params;
    p.style = style;
    auto painter = makeFramePainter(ctx, uint32_t(size.width), uint32_t(size.height), p, cpuThreads);
    std::map<std::string, std::vector<double>> stages;
    std::vector<double> strokes, quads, fragments, raw, mask, painting, gpu;
    std::vector<std::vector<double>> perLayer;
    // The paintings are kept for the warping error; their memory is taken (and faulted in) before the
    // clock starts, or every kept frame grows the heap and the painter's next allocations land on fresh
    // pages, which the stages' times would then include.
    outputs.resize(frames.size());
    for (cv::Mat& o : outputs) o = cv::Mat(size, CV_8UC3, cv::Scalar::all(0));
    for (size_t i = 0; i < frames.size(); ++i) {
        FrameResult r = painter->paint(frames[i]);
        cv::cvtColor(r.painting, outputs[i], cv::COLOR_RGBA2RGB);
        if (int(i) < warmup) continue;
        for (const auto& [stage, ms] : r.stagesMs) stages[stageName(stage)].push_back(ms);
        stages["total"].push_back(r.totalMs);
        double q = 0;
        for (size_t l = 0; l < r.quadsPerLayer.size(); ++l) {
            if (perLayer.size() <= l) perLayer.resize(l + 1);
            perLayer[l].push_back(double(r.quadsPerLayer[l]));
            q += double(r.quadsPerLayer[l]);
        }
        strokes.push_back(double(strokeCount(r)));
        quads.push_back(q);
        fragments.push_back(double(r.fragments));
        double gpuMs = 0;
        for (const auto& [pass, ms] : r.passesMs) gpuMs += ms;
        gpu.push_back(gpuMs);
        // The driver's own limit: the same instance buffer again, with a flat shader.
        raw.push_back(painter->rawDrawMs());
        // And the cheapest textured brush: what one brush fetch costs, and what the relief costs on top.
        if (style == Style::Curly) mask.push_back(painter->maskDrawMs());
        painting.push_back(r.stagesMs.count(Stage::Painting) ? r.stagesMs.at(Stage::Painting) : 0.0);

        FrameTiming t;
        t.index = int(i);
        t.strokes = strokeCount(r);
        t.quadsPerLayer = r.quadsPerLayer;
        t.stagesMs = stageTimesByName(r.stagesMs);
        t.passesMs = r.passesMs;
        t.totalMs = r.totalMs;
        timings.push_back(std::move(t));
    }
    // The same frames on the command line's clip schedule (each frame's CPU stages while the GPU
    // paints the frame before): a frame's wall time there, one result to the next.
    {
        auto overlapped = makeFramePainter(ctx, uint32_t(size.width), uint32_t(size.height), p, cpuThreads);
        std::vector<double> period;
        for (size_t i = 0; i < frames.size(); ++i)
            if (std::optional<FrameResult> r = overlapped->paintOverlapped(frames[i]); r && int(i) > warmup)
                period.push_back(r->totalMs);
        overlapped->finishOverlapped();
        run.overlappedMs = period.empty() ? 0 : median(period);
    }
    run.frames = int(strokes.size());
    for (auto& [stage, v] : stages) run.stages[stage] = statsOf(v);
    run.strokes = statsOf(strokes);
    run.quads = statsOf(quads);
    run.fragments = statsOf(fragments);
    run.gpuStages = statsOf(gpu);
    for (auto& l : perLayer) run.quadsPerLayer.push_back(median(l));
    run.quadsPerStroke = run.strokes.median > 0 ? run.quads.median / run.strokes.median : 0;
    run.rawDrawMs = median(raw);
    run.paintingVsRaw = run.rawDrawMs > 0 ? median(painting) / run.rawDrawMs : 0;
    run.maskDrawMs = mask.empty() ? 0 : median(mask);
    const double total = run.stages["total"].median;
    run.msPerMegapixel = total / (double(size.area()) / 1e6);
    run.msPer10kStrokes = run.strokes.median > 0 ? total / (run.strokes.median / 1e4) : 0;
    return run;
}

}  // namespace

std::vector<BenchRun> runBench(const gpu::Context& ctx, const BenchOptions& o, const BenchProgress& progress) {
    if (o.clips.empty() || o.sizes.empty() || o.styles.empty()) throw Error("bench: nothing to run");
    if (o.frames < 1 || o.warmup < 0) throw Error("bench: frames must be >= 1 and warmup >= 0");
    std::vector<BenchRun> runs;
    for (const BenchClip& clip : o.clips) {
        for (cv::Size size : o.sizes) {
            const std::vector<cv::Mat> frames = clipFrames(clip, size, o.warmup + o.frames);
            const size_t peerFrom = size_t(o.warmup), peerCount = size_t(std::min(o.peerFrames, o.frames));
            std::vector<PeerOutput> peers;
            if (o.peers && clip.peers && peerCount >= 1) {
                if (progress) progress(clip.name + " " + sizeName(size) + ": peers");
                peers = runPeers({frames.begin() + long(peerFrom), frames.begin() + long(peerFrom + peerCount)}, o.workDir);
            }
            for (Style style : o.styles) {
                if (progress) progress(clip.name + " " + sizeName(size) + ": " + styleName(style));
                std::vector<cv::Mat> outputs;
                std::vector<FrameTiming> timings;
                BenchRun run = paintRun(ctx, clip, size, style, style == Style::Curly ? o.curly : o.impressionist,
                                        o.cpuThreads, frames, o.warmup, outputs, timings);
                run.warpingError = warpingError(frames, outputs, 0, frames.size(), &run.warpingErrorFloor);
                run.oursOnPeerFrames = warpingError(frames, outputs, peerFrom, peerCount);
                // Our time on the peers' frames, for a ratio on the same frames.
                std::vector<double> ours;
                for (size_t k = 0; k < peerCount && k < timings.size(); ++k) ours.push_back(timings[k].totalMs);
                for (const PeerOutput& p : peers) {
                    PeerFigures f;
                    f.name = p.result.name;
                    f.skipped = p.result.skipped;
                    if (f.skipped.empty()) {
                        f.msPerFrame = median(p.result.msPerFrame);
                        f.ratio = median(ours) > 0 ? f.msPerFrame / median(ours) : 0;
                        f.warpingError = p.warpingError;
                    }
                    run.peers.push_back(f);
                }
                run.perFrame = std::move(timings);
                runs.push_back(std::move(run));
            }
        }
    }
    return runs;
}

nlohmann::json benchJson(const gpu::Context& ctx, const std::vector<BenchRun>& runs) {
    using nlohmann::json;
    const auto stats = [](const StageStats& s) { return json{{"median", s.median}, {"min", s.min}, {"max", s.max}}; };
    json out{{"device", ctx.deviceName()},
             {"device_type", deviceTypeName(ctx.properties().deviceType)},
             {"driver", ctx.driverDescription()},
             {"runs", json::array()}};
    for (const BenchRun& r : runs) {
        TimingReport report;
        report.device = ctx.deviceName();
        report.driver = ctx.driverDescription();
        report.style = r.style;
        report.width = r.size.width;
        report.height = r.size.height;
        report.frames = r.perFrame;
        json j = toJson(report);  // the DESIGN.md schema: frames and summary.median_ms
        json minMs = json::object(), maxMs = json::object();
        for (const auto& [stage, s] : r.stages) {
            j["summary"]["median_ms"][stage] = s.median;
            minMs[stage] = s.min;
            maxMs[stage] = s.max;
        }
        j["summary"]["min_ms"] = minMs;
        j["summary"]["max_ms"] = maxMs;
        j["clip"] = r.clip;
        j["strokes_per_frame"] = stats(r.strokes);
        j["quads_per_frame"] = stats(r.quads);
        j["fragments_per_frame"] = stats(r.fragments);
        j["gpu_stages_ms"] = stats(r.gpuStages);
        j["gpu_stages_fps"] = framesPerSecond(r.gpuStages.median);
        j["quads_per_layer"] = r.quadsPerLayer;
        j["quads_per_stroke"] = r.quadsPerStroke;
        j["raw_draw_ms"] = r.rawDrawMs;
        j["painting_vs_raw"] = r.paintingVsRaw;
        if (r.overlappedMs > 0) j["overlapped_ms"] = r.overlappedMs;
        if (r.maskDrawMs > 0) {
            j["mask_draw_ms"] = r.maskDrawMs;
            j["mask_vs_raw"] = r.rawDrawMs > 0 ? r.maskDrawMs / r.rawDrawMs : 0;
        }
        j["ms_per_megapixel"] = r.msPerMegapixel;
        j["ms_per_10k_strokes"] = r.msPer10kStrokes;
        j["warping_error"] = r.warpingError;
        j["warping_error_input_floor"] = r.warpingErrorFloor;
        j["warping_error_on_peer_frames"] = r.oursOnPeerFrames;
        json peers = json::array();
        for (const PeerFigures& p : r.peers) {
            json pj{{"name", p.name}};
            if (!p.skipped.empty()) {
                pj["skipped"] = p.skipped;
            } else {
                pj["ms_per_frame"] = p.msPerFrame;
                pj["times_slower_than_ours"] = p.ratio;
                pj["warping_error"] = p.warpingError;
            }
            peers.push_back(pj);
        }
        j["peers"] = peers;
        out["runs"].push_back(j);
    }
    return out;
}

std::map<std::string, std::string> benchCharts(const std::vector<BenchRun>& runs, const std::string& device) {
    std::map<std::string, std::vector<ChartBar>> bySize;
    for (const BenchRun& r : runs) {
        ChartBar bar;
        bar.label = r.clip + " · " + r.style;
        for (const auto& [stage, s] : r.stages)
            if (stage != "total") bar.stages.emplace_back(stage, s.median);
        bySize[sizeName(r.size)].push_back(std::move(bar));
    }
    std::map<std::string, std::string> charts;
    for (const auto& [size, bars] : bySize)
        charts[size] = stackedBarSvg("Median ms per frame by stage, " + size + ", " + device, "ms", bars);
    return charts;
}

std::string benchTable(const std::vector<BenchRun>& runs) {
    std::ostringstream t;
    char line[512];
    std::snprintf(line, sizeof line, "%-28s %-13s %-9s %8s %8s %8s %8s %8s %9s %9s %8s %7s %8s\n", "clip", "style",
                  "size", "total", "min", "max", "painting", "raw", "paint/raw", "strokes", "quads", "ms/MP",
                  "warp err");
    t << line;
    for (const BenchRun& r : runs) {
        const auto at = [&](const char* s) { return r.stages.count(s) ? r.stages.at(s).median : 0.0; };
        std::snprintf(line, sizeof line, "%-28s %-13s %-9s %8.1f %8.1f %8.1f %8.1f %8.1f %9.2f %9.0f %8.0f %7.1f %8.5f\n",
                      r.clip.substr(0, 28).c_str(), r.style.c_str(), sizeName(r.size).c_str(), at("total"),
                      r.stages.at("total").min, r.stages.at("total").max, at("painting"), r.rawDrawMs, r.paintingVsRaw,
                      r.strokes.median, r.quads.median, r.msPerMegapixel, r.warpingError);
        t << line;
        std::string stages = "    stages (median ms):";
        for (const auto& [stage, s] : r.stages)
            if (stage != "total") {
                std::snprintf(line, sizeof line, " %s %.1f", stage.c_str(), s.median);
                stages += line;
            }
        t << stages << "\n";
        if (r.gpuStages.median > 0) {
            std::snprintf(line, sizeof line, "    GPU stages (every timestamped pass): %.1f ms (%.1f-%.1f) = %.1f fps\n",
                          r.gpuStages.median, r.gpuStages.min, r.gpuStages.max, framesPerSecond(r.gpuStages.median));
            t << line;
        }
        if (r.overlappedMs > 0) {
            std::snprintf(line, sizeof line,
                          "    overlapped (the command line's clip schedule): %.1f ms a frame = %.1f fps, %.2fx the total\n",
                          r.overlappedMs, framesPerSecond(r.overlappedMs), r.overlappedMs / r.stages.at("total").median);
            t << line;
        }
        if (r.maskDrawMs > 0 && r.rawDrawMs > 0) {
            std::snprintf(line, sizeof line,
                          "    mask-only draw (brush mask, no relief or light): %.1f ms = %.2fx raw; painting = %.2fx it\n",
                          r.maskDrawMs, r.maskDrawMs / r.rawDrawMs, at("painting") / r.maskDrawMs);
            t << line;
        }
        for (const PeerFigures& p : r.peers) {
            if (!p.skipped.empty())
                std::snprintf(line, sizeof line, "    peer %-22s skipped: %s\n", p.name.c_str(), p.skipped.c_str());
            else
                std::snprintf(line, sizeof line, "    peer %-22s %9.1f ms/frame = %6.1fx ours; warping error %.5f (ours %.5f)\n",
                              p.name.c_str(), p.msPerFrame, p.ratio, p.warpingError, r.oursOnPeerFrames);
            t << line;
        }
    }
    return t.str();
}

}  // namespace impasto
