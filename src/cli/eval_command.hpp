// `impasto eval INPUT OUTPUT [--strokes DIR [--explain DIR]] [--frames N] [--json FILE]`: how steady a
// painted clip is, for any input/output pair: the temporal warping error of OUTPUT against the motion of
// INPUT, the input's own floor, with a --dump-strokes folder the strokes' survival, and with --explain
// the error charged to what happened to the strokes.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace impasto::cli {

struct EvalOptions {
    std::string input, output;
    std::string strokes;  // a --dump-strokes folder
    std::string explain;  // a folder for the error pictures: charges the error to the strokes' changes
    std::string json;
    int frames = 0;     // 0 = all
    std::string range;  // "A:B": compare frames [A, B) of both clips; empty = all
};

void addEvalCommand(CLI::App& app, EvalOptions& options);
int runEval(const EvalOptions& options);

}  // namespace impasto::cli
