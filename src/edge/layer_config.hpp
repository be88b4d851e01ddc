// The Vulkan layer's settings, from a file in vkBasalt's manner: `key = value` lines, `#` comments, and
// sections `[app:NAME]` whose keys apply only to the program whose executable is named NAME.
//   style = curly | impressionist      preset = NAME          config = FILE.json (the CLI's --config)
//   seed = N                           toggleKey = Home (an X11 keysym name)
//   enableOnLaunch = true | false      latency = pipelined | synchronous
// The file: IMPASTO_CONFIG_FILE, else ./impasto.conf, $XDG_CONFIG_HOME/impasto/impasto.conf,
// ~/.config/impasto/impasto.conf, /etc/impasto/impasto.conf; none at all means the defaults.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "base/params.hpp"
#include "impasto/post_process.hpp"

namespace impasto {

struct LayerSettings {
    Style style = Style::Curly;
    std::string preset;      // "" = the style's own
    std::string configFile;  // "" = none
    uint32_t seed = 1;
    std::string toggleKey = "Home";
    bool enableOnLaunch = true;
    Latency latency = Latency::Pipelined;  // shapes a frame late, or a GPU round trip a frame
    std::string source;  // the file they came from, "" for the defaults
};

// The first settings file that exists (see above), or "" when there is none.
std::string findLayerConfigFile();

// The settings `text` gives the program `executable` (its file name alone). A bad line is an Error
// naming `origin`, the line and what is wrong.
LayerSettings parseLayerSettings(const std::string& text, const std::string& executable, const std::string& origin);

// findLayerConfigFile, read and parsed for `executable`.
LayerSettings loadLayerSettings(const std::string& executable);

// The file name of the running program (/proc/self/exe).
std::string executableName();

}  // namespace impasto
