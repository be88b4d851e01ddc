#include "cli/config_command.hpp"

#include <cstdio>

#include "config/config.hpp"
#include "config/param_table.hpp"

namespace impasto::cli {

void addConfigCommand(CLI::App& app, ConfigOptions& o) {
    std::string presets;
    for (auto& n : presetNames()) presets += (presets.empty() ? "" : ", ") + n;
    CLI::App* cmd = app.add_subcommand("config", "Print the parameters of a preset (and a config file) as JSON");
    cmd->add_option("--preset", o.preset, "Named parameter set: " + presets)->capture_default_str();
    cmd->add_option("--config", o.config, "JSON file whose keys override the preset");
    cmd->add_flag("--describe", o.describe,
                  "Instead of the JSON, every parameter: its key, value, kind and accepted values, and what it does");
}

int runConfig(const ConfigOptions& o) {
    PaintParams p = presetParams(o.preset);
    if (!o.config.empty()) p = loadConfigFile(o.config, p);
    if (o.describe)
        std::printf("%s", describeParams(p).c_str());
    else
        std::printf("%s\n", toJson(p).dump(2).c_str());
    return 0;
}

}  // namespace impasto::cli
