// `impasto config [--preset NAME] [--config FILE]`: prints the effective parameters as JSON, the
// starting point for a config file of one's own.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace impasto::cli {

struct ConfigOptions {
    std::string preset = "default";
    std::string config;
};

void addConfigCommand(CLI::App& app, ConfigOptions& options);
int runConfig(const ConfigOptions& options);

}  // namespace impasto::cli
