#include "edge/layer_config.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "base/error.hpp"
#include "config/enum_names.hpp"

namespace impasto {
namespace {

std::string trim(const std::string& s) {
    const size_t a = s.find_first_not_of(" \t\r");
    if (a == std::string::npos) return "";
    const size_t b = s.find_last_not_of(" \t\r");
    return s.substr(a, b - a + 1);
}

bool parseBool(const std::string& v, bool& out) {
    if (v == "true" || v == "1" || v == "yes" || v == "on") return out = true, true;
    if (v == "false" || v == "0" || v == "no" || v == "off") return out = false, true;
    return false;
}

// The file's names of the values of Latency.
const EnumName<Latency> kLatencyNames[] = {{Latency::Pipelined, "pipelined"}, {Latency::Synchronous, "synchronous"}};

}  // namespace

std::string findLayerConfigFile() {
    namespace fs = std::filesystem;
    if (const char* f = std::getenv("IMPASTO_CONFIG_FILE"); f && *f) return f;
    std::vector<std::string> candidates{"impasto.conf"};
    if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x) candidates.push_back(std::string(x) + "/impasto/impasto.conf");
    if (const char* h = std::getenv("HOME"); h && *h) candidates.push_back(std::string(h) + "/.config/impasto/impasto.conf");
    candidates.push_back("/etc/impasto/impasto.conf");
    std::error_code ec;
    for (const std::string& c : candidates)
        if (fs::is_regular_file(c, ec)) return c;
    return "";
}

LayerSettings parseLayerSettings(const std::string& text, const std::string& executable, const std::string& origin) {
    LayerSettings s;
    s.source = origin;
    std::istringstream in(text);
    std::string line, section;
    for (int n = 1; std::getline(in, line); ++n) {
        const std::string where = origin + " line " + std::to_string(n) + ": ";
        line = trim(line.substr(0, line.find('#')));
        if (line.empty()) continue;
        if (line.front() == '[') {
            if (line.back() != ']' || line.rfind("[app:", 0) != 0 || line.size() <= 6)
                throw Error(where + "a section is [app:NAME], got " + line);
            section = trim(line.substr(5, line.size() - 6));
            continue;
        }
        const size_t eq = line.find('=');
        if (eq == std::string::npos) throw Error(where + "expected key = value, got " + line);
        const std::string key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
        const bool applies = section.empty() || section == executable;
        if (key == "style") {
            const std::optional<Style> style = enumFromName<Style>(value);
            if (!style)
                throw Error(where + "style must be " + enumNameList<Style>(", ", " or ") + ", got '" + value + "'");
            if (applies) s.style = *style;
        } else if (key == "preset") {
            if (applies) s.preset = value;
        } else if (key == "config") {
            if (applies) s.configFile = value;
        } else if (key == "seed") {
            char* end = nullptr;
            const unsigned long v = std::strtoul(value.c_str(), &end, 10);
            if (value.empty() || *end != '\0' || value[0] == '-') throw Error(where + "seed must be a number, got '" + value + "'");
            if (applies) s.seed = uint32_t(v);
        } else if (key == "toggleKey") {
            if (value.empty()) throw Error(where + "toggleKey is empty");
            if (applies) s.toggleKey = value;
        } else if (key == "latency") {
            const auto* named = std::find_if(std::begin(kLatencyNames), std::end(kLatencyNames),
                                             [&](const EnumName<Latency>& n) { return value == n.name; });
            if (named == std::end(kLatencyNames))
                throw Error(where + "latency must be pipelined or synchronous, got '" + value + "'");
            if (applies) s.latency = named->value;
        } else if (key == "enableOnLaunch") {
            bool b;
            if (!parseBool(value, b)) throw Error(where + "enableOnLaunch must be true or false, got '" + value + "'");
            if (applies) s.enableOnLaunch = b;
        } else {
            throw Error(where + "unknown key '" + key + "' (style, preset, config, seed, toggleKey, enableOnLaunch, latency)");
        }
    }
    return s;
}

LayerSettings loadLayerSettings(const std::string& executable) {
    const std::string file = findLayerConfigFile();
    if (file.empty()) return {};
    std::ifstream in(file);
    if (!in) throw Error("cannot read the layer's settings '" + file + "'");
    std::stringstream text;
    text << in.rdbuf();
    return parseLayerSettings(text.str(), executable, file);
}

std::string executableName() {
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec ? std::string() : exe.filename().string();
}

}  // namespace impasto
