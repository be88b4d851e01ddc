// `impasto farm INPUT OUTPUT --chunks N [--overlap W] --scheduler slurm|local [--partition P] [--wait]`:
// a film painted in chunks in parallel, on a Slurm cluster or on this machine, and joined seamlessly
// (src/farm). The same command again paints only the chunks that are missing or failed.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "cli/paint_command.hpp"
#include "farm/slurm.hpp"

namespace impasto::cli {

// Frames a chunk that does not start at a scene cut paints before its range: its strokes settle, and
// the join dissolves into it over them.
constexpr int kDefaultOverlap = 16;

struct FarmOptions {
    PaintOptions look;  // input, output and the options that decide the painting
    int chunks = 0;
    int overlap = kDefaultOverlap;
    std::string scheduler;
    SlurmOptions slurm;
    bool wait = false;
    int jobs = 0;       // local: chunks painted at once (0 = all)
    std::string work;   // the work folder (default: beside OUTPUT)
};

void addFarmCommand(CLI::App& app, FarmOptions& options);
int runFarm(const FarmOptions& options);

}  // namespace impasto::cli
