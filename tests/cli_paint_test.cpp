// `impasto paint` run as a user would: it paints, writes what it is asked to, and meets bad input
// with one clear line, the right exit code (2 usage, 1 runtime) and no file left behind.
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/image_io.hpp"
#include "support/gpu_test.hpp"
#include "support/run_cli.hpp"

namespace impasto {
namespace {

namespace fs = std::filesystem;
using testing::freshDir;
using testing::lineCount;
using testing::readFile;
using testing::runImpasto;

std::string q(const fs::path& p) { return testing::quoted(p); }
const std::string kFruits = q(testing::photoPath("fruits.jpg"));

// Nothing but the named files in the folder: no temporary or partial output anywhere.
void expectOnly(const fs::path& dir, std::set<std::string> names) {
    std::set<std::string> found;
    for (auto& e : fs::directory_iterator(dir)) found.insert(e.path().filename().string());
    EXPECT_EQ(found, names);
}

void expectOneLineError(const testing::CliRun& r, int code, const std::string& mention) {
    EXPECT_EQ(r.exitCode, code) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("impasto: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(mention), std::string::npos) << "expected '" << mention << "' in: " << r.err;
}

TEST(CliPaint, PaintsAPhotoWithDumpsTimingsAndDebugViews) {
    fs::path dir = freshDir("paint");
    auto r = runImpasto("paint " + kFruits + " " + q(dir / "out.png") + " --size 400x300 --seed 3 --dump-strokes " +
                        q(dir / "strokes") + " --timings " + q(dir / "t.json") + " --debug-dir " + q(dir / "dbg"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
    cv::Mat out = readImageRgb8((dir / "out.png").string());
    EXPECT_EQ(out.cols, 400);
    EXPECT_EQ(out.rows, 300);

    std::string csv = readFile(dir / "strokes" / "strokes_00000.csv");
    ASSERT_EQ(csv.rfind("id,layer,x,y\n", 0), 0u);
    std::istringstream lines(csv.substr(13));
    std::set<long> ids;
    std::string line;
    while (std::getline(lines, line)) {
        long id;
        int layer;
        double x, y;
        ASSERT_EQ(std::sscanf(line.c_str(), "%ld,%d,%lf,%lf", &id, &layer, &x, &y), 4) << line;
        EXPECT_TRUE(ids.insert(id).second) << "duplicate id " << id;
        EXPECT_GE(layer, 0);
        EXPECT_LE(layer, 2);
        EXPECT_TRUE(x >= 0 && x <= 400 && y >= 0 && y <= 300) << line;
    }
    EXPECT_GT(ids.size(), 100u);

    auto j = nlohmann::json::parse(readFile(dir / "t.json"));
    EXPECT_EQ(j["width"], 400);
    EXPECT_EQ(j["height"], 300);
    EXPECT_EQ(j["style"], "curly");
    EXPECT_FALSE(j["device"].get<std::string>().empty());
    ASSERT_EQ(j["frames"].size(), 1u);
    EXPECT_EQ(j["frames"][0]["strokes"], ids.size());
    for (const char* stage : {"tensor_field", "tracking", "warping", "tracing", "painting", "readback"}) {
        EXPECT_TRUE(j["frames"][0]["stages_ms"].contains(stage)) << stage;
        EXPECT_TRUE(j["summary"]["median_ms"].contains(stage)) << stage;
    }
    EXPECT_GT(j["frames"][0]["total_ms"].get<double>(), 0.0);
    for (const char* png : {"tensor_field.png", "skeletons.png", "detail_layer0.png"})
        EXPECT_TRUE(fs::exists(dir / "dbg" / png)) << png;
}

TEST(CliPaint, SameSeedSameFileOtherSeedOtherFile) {
    fs::path dir = freshDir("seed");
    for (auto [name, seed] : {std::pair{"a.png", "5"}, {"b.png", "5"}, {"c.png", "6"}})
        ASSERT_EQ(runImpasto("paint " + kFruits + " " + q(dir / name) + " --size 256x240 -q --seed " + seed).exitCode,
                  0);
    EXPECT_EQ(readFile(dir / "a.png"), readFile(dir / "b.png"));
    EXPECT_NE(readFile(dir / "a.png"), readFile(dir / "c.png"));
}

TEST(CliPaint, AcceptsGreySixteenBitAndAlphaImages) {
    fs::path dir = freshDir("formats");
    cv::Mat rgb = testing::loadPhoto("fruits.jpg", {160, 120});
    cv::Mat grey16, rgba;
    cv::Mat grey;
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
    grey.convertTo(grey16, CV_16U, 257.0);
    cv::imwrite((dir / "grey16.png").string(), grey16);
    cv::cvtColor(rgb, rgba, cv::COLOR_RGB2BGRA);
    cv::imwrite((dir / "rgba.png").string(), rgba);
    for (const char* in : {"grey16.png", "rgba.png"}) {
        auto r = runImpasto("paint " + q(dir / in) + " " + q(dir / (std::string("p_") + in + ".jpg")) + " -q");
        EXPECT_EQ(r.exitCode, 0) << in << ": " << r.err;
    }
}

TEST(CliPaint, MissingInputFailsAndLeavesTheExistingOutputAlone) {
    fs::path dir = freshDir("missing");
    { std::ofstream(dir / "out.png") << "precious"; }
    auto r = runImpasto("paint " + q(dir / "nope.jpg") + " " + q(dir / "out.png"));
    expectOneLineError(r, 1, "nope.jpg");
    EXPECT_EQ(readFile(dir / "out.png"), "precious");
    expectOnly(dir, {"out.png"});
}

TEST(CliPaint, UnreadableInputsFailCleanly) {
    fs::path dir = freshDir("unreadable");
    { std::ofstream(dir / "text.png") << "this is not a png"; }
    { std::ofstream(dir / "empty.jpg"); }
    std::string png = readFile(testing::photoPath("graf1.png"));
    { std::ofstream(dir / "truncated.png", std::ios::binary) << png.substr(0, png.size() / 3); }
    for (const char* in : {"text.png", "empty.jpg", "truncated.png"}) {
        auto r = runImpasto("paint " + q(dir / in) + " " + q(dir / "out.png"));
        expectOneLineError(r, 1, in);
    }
    expectOnly(dir, {"text.png", "empty.jpg", "truncated.png"});
}

TEST(CliPaint, BadOutputsAreRefusedBeforeAnyWork) {
    fs::path dir = freshDir("outputs");
    expectOneLineError(runImpasto("paint " + kFruits + " " + q(dir / "out.xyz")), 2, "out.xyz");
    expectOneLineError(runImpasto("paint " + kFruits + " " + q(dir / "no" / "such" / "out.png")), 1, "out.png");
    fs::copy_file(testing::photoPath("fruits.jpg"), dir / "same.jpg");
    expectOneLineError(runImpasto("paint " + q(dir / "same.jpg") + " " + q(dir / "same.jpg")), 2, "same.jpg");
    { std::ofstream(dir / "afile") << "x"; }
    expectOneLineError(runImpasto("paint " + kFruits + " " + q(dir / "o.png") + " --dump-strokes " + q(dir / "afile")),
                       2, "afile");
    expectOnly(dir, {"same.jpg", "afile"});
}

TEST(CliPaint, OutputUnderAFileIsRefused) {
    fs::path dir = freshDir("underfile");
    { std::ofstream(dir / "plain") << "x"; }
    expectOneLineError(runImpasto("paint " + kFruits + " " + q(dir / "plain" / "out.png")), 1, "out.png");
    expectOnly(dir, {"plain"});
}

TEST(CliPaint, SizesBeyondTheDeviceLimitAreRefusedWithTheLimit) {
    fs::path dir = freshDir("limit");
    uint32_t limit = testing::validatedContext().properties().limits.maxImageDimension2D;
    auto r = runImpasto("paint " + kFruits + " " + q(dir / "out.png") + " --size " + std::to_string(limit + 1) + "x8");
    expectOneLineError(r, 1, std::to_string(limit));
    expectOnly(dir, {});
}

TEST(CliPaint, UsageErrorsExitTwoWithOneLine) {
    fs::path dir = freshDir("usage");
    std::string out = " ";  // appended, not " " + q(...): GCC 12's false -Wrestrict, bug 105329
    out += q(dir / "o.png");
    expectOneLineError(runImpasto("paint " + kFruits + out + " --size 0x0"), 2, "--size");
    expectOneLineError(runImpasto("paint " + kFruits + out + " --size -3x4"), 2, "--size");
    expectOneLineError(runImpasto("paint " + kFruits + out + " --size bigxsmall"), 2, "--size");
    expectOneLineError(runImpasto("paint " + kFruits + out + " --style cubist"), 2, "cubist");
    expectOneLineError(runImpasto("paint " + kFruits + out + " --preset nonesuch"), 2, "nonesuch");
    expectOneLineError(runImpasto("paint " + kFruits + out + " --canvas red"), 2, "red");
    expectOneLineError(runImpasto("paint " + kFruits + out + " --config " + q(dir / "none.json")), 2, "none.json");
    { std::ofstream(dir / "bad.json") << "{\"seed\": "; }
    expectOneLineError(runImpasto("paint " + kFruits + out + " --config " + q(dir / "bad.json")), 2, "bad.json");
    expectOneLineError(runImpasto("paint " + kFruits + out + " --frobnicate"), 2, "frobnicate");
    expectOneLineError(runImpasto("paint " + kFruits + out + " --seed many"), 2, "seed");
    expectOneLineError(runImpasto(""), 2, "subcommand");
    expectOneLineError(runImpasto("paint"), 2, "INPUT");
    expectOnly(dir, {"bad.json"});
}

TEST(CliPaint, HelpExplainsTheCommands) {
    auto r = runImpasto("paint --help");
    EXPECT_EQ(r.exitCode, 0);
    for (const char* word : {"INPUT", "OUTPUT", "--style", "--seed", "--size", "--canvas", "--dump-strokes",
                             "--timings", "--preset", "--config", "--debug-dir"})
        EXPECT_NE(r.out.find(word), std::string::npos) << word;
}

TEST(CliPaint, ConfigDescribesEveryParameter) {
    auto r = runImpasto("config --preset fine --describe");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    for (const char* part : {"curly.layers[].cellPx", "= 10, 8, 4.5, 3", "(number >= 1)", "impressionist.flow",
                             "tracker.kind", "(sift | klt)", "canvas", "#FFFFFF"})
        EXPECT_NE(r.out.find(part), std::string::npos) << part << "\n" << r.out;
}

TEST(CliPaint, ConfigRoundTripsThroughAFile) {
    fs::path dir = freshDir("config");
    auto dump = runImpasto("config --preset bold");
    ASSERT_EQ(dump.exitCode, 0) << dump.err;
    { std::ofstream(dir / "bold.json") << dump.out; }
    auto again = runImpasto("config --config " + q(dir / "bold.json"));
    ASSERT_EQ(again.exitCode, 0) << again.err;
    EXPECT_EQ(nlohmann::json::parse(again.out), nlohmann::json::parse(dump.out));
    auto r = runImpasto("paint " + kFruits + " " + q(dir / "o.png") + " --size 200x150 -q --config " + q(dir / "bold.json"));
    EXPECT_EQ(r.exitCode, 0) << r.err;
}

}  // namespace
}  // namespace impasto
