// Determinism: the same input, seed and device give byte-identical frames, for both styles,
// across runs and across --frames limits (frame k is the same whether the run stops at k or later), and
// the stroke dumps agree too. Another seed gives other frames.
#include <gtest/gtest.h>

#include "support/gpu_test.hpp"
#include "support/run_cli.hpp"

namespace impasto {
namespace {

namespace fs = std::filesystem;
using testing::freshDir;
using testing::readFile;
using testing::runImpasto;

std::string q(const fs::path& p) { return testing::quoted(p); }

std::string frameName(const char* stem, int i, const char* ext) {
    char name[64];
    std::snprintf(name, sizeof name, "%s_%03d.%s", stem, i, ext);
    return name;
}

class Determinism : public ::testing::TestWithParam<const char*> {};

TEST_P(Determinism, SameSeedSameBytesAcrossRunsAndFrameLimits) {
    const std::string style = GetParam();
    const fs::path dir = freshDir(std::string("determinism_") + style);
    const std::string clip = q(testing::photoPath("vtest.avi"));
    const auto paint = [&](const std::string& run, int frames, int seed) {
        fs::create_directories(dir / run);
        auto r = runImpasto("paint " + clip + " " + q(dir / run / "f_%03d.png") + " --style " + style +
                            " --size 160x120 -q --seed " + std::to_string(seed) + " --frames " +
                            std::to_string(frames) + " --dump-strokes " + q(dir / run / "strokes"));
        ASSERT_EQ(r.exitCode, 0) << r.err;
    };
    paint("a", 5, 7);
    paint("b", 5, 7);
    paint("short", 3, 7);
    paint("other", 3, 8);
    for (int i = 0; i < 5; ++i) {
        const std::string png = frameName("f", i, "png");
        char csv[32];
        std::snprintf(csv, sizeof csv, "strokes_%05d.csv", i);
        const std::string a = readFile(dir / "a" / png);
        ASSERT_FALSE(a.empty()) << png;
        EXPECT_EQ(a, readFile(dir / "b" / png)) << style << " frame " << i << " differs between two runs";
        EXPECT_EQ(readFile(dir / "a" / "strokes" / csv), readFile(dir / "b" / "strokes" / csv)) << csv;
        if (i < 3) {
            EXPECT_EQ(a, readFile(dir / "short" / png)) << style << " frame " << i << " depends on --frames";
            EXPECT_NE(a, readFile(dir / "other" / png)) << style << " frame " << i << ": another seed, same frame";
        }
    }
    EXPECT_FALSE(fs::exists(dir / "short" / frameName("f", 3, "png"))) << "--frames 3 wrote a 4th frame";
}

INSTANTIATE_TEST_SUITE_P(Styles, Determinism, ::testing::Values("curly", "impressionist"));

}  // namespace
}  // namespace impasto
