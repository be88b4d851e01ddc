// The impressionist style's bookkeeping alone (Litwinowicz 1997 §3.C: centres moved by the optical
// flow, the Delaunay mesh refined, strokes added and deleted; the bench's "triangulation" stage) on raw
// RGB frames, with no Vulkan driver, so that `valgrind --tool=callgrind` can count its instructions.
// The flow is the bench's (DIS on the frames). Only frames 1.. are measured, and callgrind counts the
// bookkeeping alone (CALLGRIND_START/STOP_INSTRUMENTATION around it; run with --instr-atstart=no).
//   impasto_impressionist_mesh FRAMES.rgb WIDTH HEIGHT [FRAMES]   (bench/impressionist_mesh.sh makes FRAMES.rgb)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <vector>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else  // without valgrind's headers (apt-get install valgrind) the counts cover the whole run
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

#include "impasto/heap_tuning.hpp"
#include "impasto/params.hpp"
#include "strokes/impressionist_coherence.hpp"
#include "track/dense_flow.hpp"

using namespace impasto;

int main(int argc, char** argv) {
    keepFreedBlocksInHeap();  // as the impasto command does, so that the stage times compare
    if (argc < 4) {
        std::fprintf(stderr, "usage: %s FRAMES.rgb WIDTH HEIGHT [FRAMES]\n", argv[0]);
        return 2;
    }
    const int width = std::atoi(argv[2]), height = std::atoi(argv[3]);
    const int wanted = argc > 4 ? std::atoi(argv[4]) : 8;
    if (width < 16 || height < 16 || wanted < 2) {
        std::fprintf(stderr, "impasto_impressionist_mesh: need WIDTH, HEIGHT >= 16 and at least 2 frames\n");
        return 2;
    }
    std::ifstream in(argv[1], std::ios::binary);
    if (!in) {
        std::fprintf(stderr, "impasto_impressionist_mesh: cannot read %s\n", argv[1]);
        return 1;
    }
    std::vector<cv::Mat> frames;
    for (int i = 0; i < wanted; ++i) {
        cv::Mat rgb(height, width, CV_8UC3);
        if (!in.read(reinterpret_cast<char*>(rgb.data), std::streamsize(rgb.total() * 3))) break;
        frames.push_back(rgb);
    }
    if (frames.size() < 2) {
        std::fprintf(stderr, "impasto_impressionist_mesh: %s holds fewer than 2 frames of %dx%d RGB\n", argv[1], width,
                     height);
        return 1;
    }

    const ImpressionistParams params = defaultParams().impressionist;
    ImpressionistStrokeSet strokes(params, defaultParams().seed);
    strokes.restart(frames[0]);
    std::vector<double> ms;
    cv::Mat previous = flowGrey(frames[0]);
    for (size_t i = 1; i < frames.size(); ++i) {
        const cv::Mat grey = flowGrey(frames[i]);
        const cv::Mat flow = denseFlow(previous, grey, params.flow);
        CALLGRIND_START_INSTRUMENTATION;
        const ImpressionistUpdateStats st = strokes.moveAddDelete(flow);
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
