// `impasto bench INPUT [--style S] [--size WxH ...] [--frames N] [--warmup K] [--json FILE] [--svg FILE]`:
// how fast, where the time goes, and how it compares — per-stage medians, min and max of real clips at
// the papers' sizes, the driver's own limit, and peer filters on the same frames (src/bench).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace impasto::cli {

struct BenchCommandOptions {
    std::string input;
    std::string range;  // "A:B": the input's frames [A, B), looped when the run needs more
    std::string knownMotion;  // a photo: also paint a virtual camera moving over it
    std::string style = "both";
    std::vector<std::string> sizes;
    int frames = 10, warmup = 2, peerFrames = 3;
    std::string peers = "on";
    std::string json, svg;
    std::string device;
    std::string config;  // a JSON parameter file over both styles' presets
    bool quiet = false;
};

void addBenchCommand(CLI::App& app, BenchCommandOptions& options);
int runBench(const BenchCommandOptions& options);

}  // namespace impasto::cli
