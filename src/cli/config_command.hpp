// `impasto config [--preset NAME] [--config FILE] [--describe]`: prints the effective parameters as JSON,
// the starting point for a config file of one's own, or with --describe what each of them means.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace impasto::cli {

struct ConfigOptions {
    std::string preset = "default";
    std::string config;
    bool describe = false;
};

void addConfigCommand(CLI::App& app, ConfigOptions& options);
int runConfig(const ConfigOptions& options);

}  // namespace impasto::cli
