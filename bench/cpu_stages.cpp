// The curly style's CPU stages alone — tracking, warping, tracing and the quads — on raw RGB frames,
// with the tensor field made by the CPU reference (tests/support) instead of the GPU, so that no
// Vulkan driver runs and `valgrind --tool=callgrind` can count instructions: on a shared 2-core
// machine wall time is too noisy to judge a change by, and lavapipe does not run under valgrind.
// Only frames 1.. are measured (frame 0 paints from scratch); callgrind counts from the first of
// them on (CALLGRIND_START_INSTRUMENTATION; run it with --instr-atstart=no).
//   impasto_cpu_stages FRAMES.rgb WIDTH HEIGHT [FRAMES] [--gpu-references] [--gpu-harris] [--host-field]
// (bench/cpu_stages.sh makes FRAMES.rgb). --host-field models a CPU driver, whose host makes the
// tensor field (HostTensorField) beside the tracking, as CurlyStages does there: timed on its own
// ("tensor_field"), its pyramid and detail maps read into the frame timed as "readback", and the
// strokes traced on it. Each other flag models a GPU device that makes one more piece:
// --gpu-references the tracer's reference images (frame/gpu_reference_images.hpp): they are made
// untimed, as RGBA like the GPU's readback, and only their copy out of it and the hand-over are timed
// ("readback"); --gpu-harris the tracker's Harris response (frame/gpu_harris.hpp, the same bits): made
// beforehand, untimed, and the corners selected from it where CurlyStages selects them, after the
// GPU's wait, timed with the tracking.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "base/heap_tuning.hpp"
#include "base/params.hpp"
#include "cpu_bench.hpp"
#include "edge/environment.hpp"
#include "field/host_tensor_field.hpp"
#include "frame/curly_stages.hpp"
#include "paint/stroke_quads.hpp"
#include "strokes/anchor_warp.hpp"
#include "strokes/curly_evolution.hpp"
#include "strokes/parallel_tasks.hpp"
#include "strokes/reference_image.hpp"
#include "support/tensor_field_reference.hpp"
#include "track/feature_tracker.hpp"

using namespace impasto;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    keepFreedBlocksInHeap();  // as the impasto command does, so that the stage times compare
    // The flags, wherever they are, out of the positional arguments.
    bool gpuReferences = false, gpuHarris = false, hostFields = false;
    int positional = 1;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--gpu-references") {
            gpuReferences = true;
        } else if (a == "--gpu-harris") {
            gpuHarris = true;
        } else if (a == "--host-field") {
            hostFields = true;
        } else if (a.rfind("--", 0) == 0) {
            std::fprintf(stderr, "impasto_cpu_stages: unknown option %s (--gpu-references, --gpu-harris, --host-field)\n",
                         argv[i]);
            return 2;
        } else {
            argv[positional++] = argv[i];
        }
    }
    argc = positional;
    const std::vector<cv::Mat> frames = bench::readRawFrames(argc, argv, "impasto_cpu_stages", 12);
    const PaintParams params = defaultParams();
    std::vector<int> cells;
    for (const LayerParams& l : params.curly.layers) cells.push_back(int(std::max(1.f, std::round(l.cellPx))));
    std::vector<reference::ReferenceField> fields;
    std::optional<HostTensorField> hostField;
    if (hostFields) {
        hostField.emplace(uint32_t(frames[0].cols), uint32_t(frames[0].rows), params.curly.field,
                          FieldOutputs::Pyramid, std::vector<uint32_t>(cells.begin(), cells.end()));
    } else {
        std::fprintf(stderr, "making the tensor fields of %zu frames on the CPU...\n", frames.size());
        for (const cv::Mat& rgb : frames) fields.push_back(reference::computeTensorField(rgb, params.curly.field, cells));
    }
    // What the GPU's readback would hold: makeReferences' images (the same levels) as RGBA.
    std::vector<std::vector<cv::Mat>> readbacks(gpuReferences ? frames.size() : 0);
    const std::vector<float> sigmas = referenceSigmas(params.curly);
    for (size_t i = 0; i < readbacks.size(); ++i) {
        ReferenceBuffers made;
        for (const ReferenceImage& r : makeReferences(frames[i], sigmas, made)) {
            readbacks[i].emplace_back();
            cv::cvtColor(r.rgb, readbacks[i].back(), cv::COLOR_RGB2RGBA);
        }
    }
    ReferenceBuffers handedOver;
    std::vector<cv::Mat> responses;
    if (gpuHarris) {
        CornerBuffers buffers;
        for (const cv::Mat& rgb : frames) {
            cv::Mat grey;
            cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
            responses.push_back(harrisResponse(grey, buffers).clone());
        }
    }

    // The stages as CurlyStages runs them on a GPU (src/frame/curly_stages.cpp: the reference images
    // are made beside the tracking, and timed with it, or by the GPU and copied out of its readback),
    // timed the same way, on the threads a painter would give them.
    WorkerPool pool(cpuThreadsFromEnvironment());
    UsePool use(pool);
    FeatureTracker tracker(params.tracker, gpuHarris ? CornerSource::Given : CornerSource::Detect);
    CurlyStrokeSet strokes(params.curly, params.coherence, params.seed);
    QuadBatch batch;
    std::map<std::string, std::vector<double>> ms;
    for (size_t i = 0; i < frames.size(); ++i) {
        if (i == 1) CALLGRIND_START_INSTRUMENTATION;
        auto t = Clock::now();
        FeatureMatches matches;
        cv::Mat histogram;
        double fieldMs = 0;
        const auto tracked = trackFrame(tracker, strokes, frames[i], cv::Mat(), !gpuReferences && !hostFields, true,
                                        params.coherence.minMatches, matches, histogram,
                                        hostFields ? hostFieldTask(*hostField, frames[i], fieldMs) : std::function<void()>());
        double tracking = msBetween(t, tracked);
        t = Clock::now();
        if (gpuReferences)
            strokes.useReferences(copyReferences(readbacks[i], frames[i].cols, frames[i].rows, handedOver), frames[i]);
        TensorPyramid pyramid;
        std::vector<DetailMap> detail;
        if (hostFields) {
            pyramid = hostField->pyramid();
            detail = hostField->detailMaps();
        }
        const double readback = msSince(t);
        const CurlyFrame frame{frames[i], hostFields ? pyramid : fields[i].pyramid,
                               hostFields ? detail : fields[i].detail, int(i)};
        t = Clock::now();
        if (i > 0) strokes.moveInto(warpAnchors(strokes.trackedPoints(), matches));
        const double warping = msSince(t);
        if (gpuHarris) {
            t = Clock::now();
            tracker.setCorners(responses[i]);
            tracking += msSince(t);
        }
        t = Clock::now();
        if (i == 0)
            strokes.restart(frame);
        else
            strokes.advance(frame);
        const std::vector<Stroke> drawn = strokes.drawable();
        const auto lines = strokes.centreLines();
        buildQuads(drawn, int(params.curly.layers.size()), params.curly, batch, &lines);
        const double tracing = msSince(t);
        if (i == 0) continue;
        ms["tracking"].push_back(tracking);
        ms["warping"].push_back(warping);
        ms["tracing"].push_back(tracing);
        if (gpuReferences || hostFields) ms["readback"].push_back(readback);
        if (hostFields) ms["tensor_field"].push_back(fieldMs);
        ms["cpu_stages"].push_back(tracking + warping + tracing + readback);
        std::printf("frame %zu: %zu strokes, %zu quads, %zu matches | tracking %.1f warping %.1f tracing %.1f "
                    "readback %.1f tensor_field %.1f ms\n",
                    i, drawn.size(), batch.quads.size(), matches.current.size(), tracking, warping, tracing, readback,
                    fieldMs);
    }
    CALLGRIND_STOP_INSTRUMENTATION;
    std::printf("median ms over %zu frames:", ms["tracking"].size());
    for (const auto& [stage, v] : ms) std::printf(" %s %.1f", stage.c_str(), median(v));
    std::printf("\n");
    return 0;
}
