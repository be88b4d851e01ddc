// `impasto bench`: paints clips at chosen sizes in both styles and reports, per stage, the median, min
// and max over the measured frames (GPU stages from timestamp queries, CPU stages from a steady clock),
// the work per frame (strokes, quads, shaded fragments), the driver's own limit (the same quads with a
// flat shader), scaling figures, the temporal warping error, and peers painting the same frames.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core/mat.hpp>

#include "base/params.hpp"
#include "bench/peers.hpp"
#include "gpu/context.hpp"
#include "io/frame_range.hpp"
#include "io/timings_json.hpp"

namespace impasto {

// One clip to paint: frames already at their final size are made per size by the harness.
struct BenchClip {
    std::string name;                  // "vtest.avi", "known motion over fruits.jpg"
    std::string path;                  // a video, sequence or image (FrameSource); empty for a photo clip
    std::string knownMotionPhoto;      // a photo: a virtual camera moving over it (eval/known_motion)
    bool peers = true;                 // the peers paint this clip too (BenchOptions::peers permitting)
    FrameRange range;                  // the frames of `path` to paint (bench --range)
};

struct BenchOptions {
    std::vector<BenchClip> clips;
    std::vector<Style> styles{Style::Curly, Style::Impressionist};
    std::vector<cv::Size> sizes;
    int frames = 10;      // measured frames per run
    int warmup = 2;       // painted first and not measured (shader compilation, first allocations)
    bool peers = true;
    int peerFrames = 3;   // the peers paint this many of the measured frames (G'MIC takes seconds each)
    PaintParams curly, impressionist;  // the parameters of each style
    std::string workDir;  // scratch space for the G'MIC peer
    size_t cpuThreads = 0;  // the painter's CPU threads (0 = the cores, at most 8)
};

struct StageStats {
    double median = 0, min = 0, max = 0;
};

struct PeerFigures {
    std::string name;
    std::string skipped;        // why it did not run, or empty
    double msPerFrame = 0;      // median
    double ratio = 0;           // peer ms / our total ms on the same frames: how many times faster we are
    double warpingError = 0;    // on the peer frames
};

struct BenchRun {
    std::string clip, style;
    cv::Size size;
    int frames = 0;
    std::map<std::string, StageStats> stages;  // every stage of the painter, plus "total"
    StageStats strokes, quads, fragments;      // per frame
    // Per frame, the sum of every timestamped GPU pass (upload, tensor field, painting, readbacks): the
    // frame's GPU work alone; 1000 / it is the GPU stages' frame rate (bench/gpu_goal.sh). On a CPU
    // driver the passes run on the same cores as the CPU stages, so it bounds nothing there.
    StageStats gpuStages;
    std::vector<double> quadsPerLayer;         // medians
    double quadsPerStroke = 0;
    double rawDrawMs = 0, paintingVsRaw = 0;   // the same quads with a flat shader; painting ms / that
    double maskDrawMs = 0;                     // curly: the same quads with the brush mask alone (0: not run)
    double overlappedMs = 0;                   // a frame's wall time on the command line's clip schedule
    double msPerMegapixel = 0, msPer10kStrokes = 0;
    double warpingError = 0, warpingErrorFloor = 0;    // over all painted frames
    double oursOnPeerFrames = 0;                       // our warping error on the peers' frames
    std::vector<PeerFigures> peers;
    std::vector<FrameTiming> perFrame;  // the measured frames
};

using BenchProgress = std::function<void(const std::string& what)>;

// Runs every clip x style x size. Throws Error for unreadable clips; peers that cannot run are reported
// as skipped, never thrown.
std::vector<BenchRun> runBench(const gpu::Context& ctx, const BenchOptions& options, const BenchProgress& progress = {});

// The DESIGN.md timings schema per run (device, width, height, style, frames' medians as summary) plus the
// fields above; one object {"device", "driver", "runs": [...]}.
nlohmann::json benchJson(const gpu::Context& ctx, const std::vector<BenchRun>& runs);

// A stacked-bar chart per size: one bar per clip x style, its stages stacked (SVG).
std::map<std::string, std::string> benchCharts(const std::vector<BenchRun>& runs, const std::string& device);

// A plain-text table for the terminal.
std::string benchTable(const std::vector<BenchRun>& runs);

}  // namespace impasto
