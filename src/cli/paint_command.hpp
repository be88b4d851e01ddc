// `impasto paint INPUT OUTPUT [options]`: the command-line contract of DESIGN.md.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "base/params.hpp"

namespace impasto::cli {

struct PaintOptions {
    std::string input, output;
    std::optional<std::string> style;  // default: the preset's (curly)
    std::optional<uint64_t> seed;
    std::string size;  // "WxH", empty = the input's size
    std::optional<std::string> canvas;
    std::string dumpStrokes, timings, debugDir;
    std::string svg, svgDir;  // the strokes as SVG: a still's file, or one per frame in a folder
    std::string timelapse;    // a still's painting being made, as a video
    double timelapseSeconds = 10;
    std::string preset = "default";
    std::string config;
    std::string device;
    std::string coherence = "on";
    std::optional<std::string> tracker;  // sift|klt
    std::optional<float> boil;
    std::string brushDir;  // the artist's brushes (readBrushDir), empty = the procedural ones
    int frames = 0;  // 0 = all
    std::string range;  // "A:B": input frames [A, B); empty = all
    int overlap = 0;    // frames painted (and written) before the range's start, for `impasto join`
    bool quiet = false, progress = false;
};

void addPaintCommand(CLI::App& app, PaintOptions& options);
int runPaint(const PaintOptions& options);

// The options that decide what a painting looks like (style, seed, size, preset, config, canvas,
// coherence, tracker, boil, brush folder): `impasto paint` and `impasto farm` take the same ones.
void addLookOptions(CLI::App& cmd, PaintOptions& options);
// The same options again as `impasto paint` arguments, for the farm's tasks: the config's path made
// absolute, since a task may run in another folder.
std::vector<std::string> lookArguments(const PaintOptions& options);
// The parameters they give; UsageError for a bad one.
PaintParams resolveParams(const PaintOptions& options);

}  // namespace impasto::cli
