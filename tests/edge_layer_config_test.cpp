// The Vulkan layer's settings file: keys, per-application sections, and a bad line named.
#include <string>

#include <gtest/gtest.h>

#include "base/error.hpp"
#include "edge/layer_config.hpp"

namespace impasto {
namespace {

const char* kSettings = R"(# a comment
style = impressionist
seed = 7   # trailing comment
toggleKey = End

[app:vkcube]
style = curly
enableOnLaunch = false
latency = synchronous

[app:other]
preset = bold
)";

TEST(LayerSettings, AnApplicationsSectionOverridesTheGlobalKeys) {
    const LayerSettings cube = parseLayerSettings(kSettings, "vkcube", "test.conf");
    EXPECT_EQ(cube.style, Style::Curly);
    EXPECT_FALSE(cube.enableOnLaunch);
    EXPECT_EQ(cube.latency, Latency::Synchronous);
    EXPECT_EQ(cube.seed, 7u);
    EXPECT_EQ(cube.toggleKey, "End");
    EXPECT_EQ(cube.preset, "");  // [app:other]'s
    const LayerSettings game = parseLayerSettings(kSettings, "game", "test.conf");
    EXPECT_EQ(game.style, Style::Impressionist);
    EXPECT_TRUE(game.enableOnLaunch);
    EXPECT_EQ(game.latency, Latency::Pipelined);
    EXPECT_EQ(game.preset, "");
    EXPECT_EQ(parseLayerSettings(kSettings, "other", "test.conf").preset, "bold");
}

TEST(LayerSettings, NothingGivesTheDefaults) {
    const LayerSettings s = parseLayerSettings("", "vkcube", "empty.conf");
    EXPECT_EQ(s.style, Style::Curly);
    EXPECT_EQ(s.toggleKey, "Home");
    EXPECT_TRUE(s.enableOnLaunch);
}

TEST(LayerSettings, ABadLineIsNamed) {
    const struct {
        const char* text;
        const char* says;
    } cases[] = {
        {"style = oil\n", "bad.conf line 1: style must be curly or impressionist"},
        {"\nseed = -3\n", "bad.conf line 2: seed must be a number"},
        {"enableOnLaunch = maybe\n", "enableOnLaunch must be true or false"},
        {"colour = red\n", "unknown key 'colour'"},
        {"latency = fast\n", "latency must be pipelined or synchronous"},
        {"[vkcube]\n", "a section is [app:NAME]"},
        {"style curly\n", "expected key = value"},
    };
    for (const auto& c : cases) {
        try {
            parseLayerSettings(c.text, "vkcube", "bad.conf");
            ADD_FAILURE() << c.text << " was accepted";
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace impasto
