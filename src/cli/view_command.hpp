// `impasto view INPUT [look options]`: the live window (src/view/), loaded as a module.
#pragma once

#include <CLI/CLI.hpp>

#include "cli/paint_command.hpp"

namespace impasto::cli {

struct ViewOptions {
    PaintOptions look;  // input, size, style, preset, config, seed ...
    int frames = 0;
    bool fps = false;
};

void addViewCommand(CLI::App& app, ViewOptions& options);
int runView(const ViewOptions& options);

}  // namespace impasto::cli
