// `impasto paint INPUT OUTPUT [options]`: the command-line contract of DESIGN.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace impasto::cli {

struct PaintOptions {
    std::string input, output;
    std::optional<std::string> style;  // default: the preset's (curly)
    std::optional<uint64_t> seed;
    std::string size;  // "WxH", empty = the input's size
    std::optional<std::string> canvas;
    std::string dumpStrokes, timings, debugDir;
    std::string preset = "default";
    std::string config;
    std::string device;
    std::string coherence = "on";
    std::optional<std::string> tracker;  // sift|klt
    std::optional<float> boil;
    int frames = 0;  // 0 = all
    bool quiet = false, progress = false;
};

void addPaintCommand(CLI::App& app, PaintOptions& options);
int runPaint(const PaintOptions& options);

}  // namespace impasto::cli
