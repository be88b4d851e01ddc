// The impressionist style's bookkeeping alone (Litwinowicz 1997 §3.C: centres moved by the optical
// flow, the Delaunay mesh refined, strokes added and deleted; the bench's "triangulation" stage) on raw
// RGB frames, with no Vulkan driver, so that `valgrind --tool=callgrind` can count its instructions.
// The flow is the bench's (DIS on the frames), and the motion the frame shares is measured from tracked
// features and kept out of the flow's noise test as the impasto command does (a still camera's
// estimate moves every centre by a few thousandths of a pixel). Only frames 1.. are measured, and callgrind counts the
// bookkeeping alone (CALLGRIND_START/STOP_INSTRUMENTATION around it; run with --instr-atstart=no).
// Its parts that split over the cores use a pool of IMPASTO_CPU_THREADS threads (the cores when unset), as
// the impasto command's do; bench/impressionist_mesh.sh counts instructions with one.
//   impasto_impressionist_mesh FRAMES.rgb WIDTH HEIGHT [FRAMES]   (bench/impressionist_mesh.sh makes FRAMES.rgb)
#include <algorithm>
#include <cstdio>
#include <vector>

#include "base/heap_tuning.hpp"
#include "base/params.hpp"
#include "cpu_bench.hpp"
#include "edge/environment.hpp"
#include "strokes/impressionist_coherence.hpp"
#include "strokes/parallel_tasks.hpp"
#include "track/dense_flow.hpp"
#include "track/dominant_motion.hpp"
#include "track/feature_tracker.hpp"

using namespace impasto;

int main(int argc, char** argv) {
    keepFreedBlocksInHeap();  // as the impasto command does, so that the stage times compare
    const std::vector<cv::Mat> frames = bench::readRawFrames(argc, argv, "impasto_impressionist_mesh", 8);

    WorkerPool pool(cpuThreadsFromEnvironment());
    UsePool use(pool);
    const PaintParams all = defaultParams();
    const ImpressionistParams& params = all.impressionist;
    ImpressionistStrokeSet strokes(params, all.seed);
    strokes.restart(frames[0]);
    std::vector<double> ms;
    FeatureTracker tracker(all.tracker);
    FlowTextureBuffers texture;
    cv::Mat previous = flowGrey(frames[0]), response;
    tracker.track(previous);
    double previousNoise = noiseSigma(previous, response);
    for (size_t i = 1; i < frames.size(); ++i) {
        const cv::Mat grey = flowGrey(frames[i]);
        cv::Mat flow = denseFlow(previous, grey, params.flow);
        const cv::Matx23f shared = dominantMotion(tracker.track(grey), grey.size(), all.coherence.minMatches).affine;
        measureFlowTexture(previous, texture);
        keepMeasurableFlow(flow, texture, previousNoise, shared, params.flowTextureToNoise);
        previousNoise = noiseSigma(grey, response);
        CALLGRIND_START_INSTRUMENTATION;
        const ImpressionistUpdateStats st = strokes.moveAddDelete(flow, shared);
        CALLGRIND_STOP_INSTRUMENTATION;
        ms.push_back(st.triangulateMs);
        std::printf("frame %zu: %zu strokes, %zu added, %zu deleted, %d refinement rounds | triangulation %.1f ms\n", i,
                    strokes.strokes().size(), st.added, st.deleted, st.refineRounds, st.triangulateMs);
        previous = grey;
    }
    std::sort(ms.begin(), ms.end());
    std::printf("median ms over %zu frames: triangulation %.1f\n", ms.size(), ms[ms.size() / 2]);
    return 0;
}
