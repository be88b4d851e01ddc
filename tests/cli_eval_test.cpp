// `impasto eval` run as a user would: the text report, the JSON file, and one-line errors with the exit
// codes of the rest of the CLI (2 for usage, 1 for runtime).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "io/stroke_dump.hpp"
#include "support/known_motion.hpp"
#include "support/run_cli.hpp"

namespace fs = std::filesystem;
using namespace impasto::testing;

namespace {

const std::string kData = "/usr/share/doc/opencv-doc/examples/data/";

// A small moving clip as a png sequence, and a "painting" of it that flickers: made once for the file.
struct Clips {
    fs::path dir;
    std::string input, steady, video, flicker, strokes;
};

const Clips& clips() {
    static const Clips c = [] {
        Clips k;
        k.dir = freshDir("cli_eval");
        const auto clip = makeKnownMotionClip(kData + "fruits.jpg", {160, 120}, 6);
        k.input = (k.dir / "in_%03d.png").string();
        k.steady = (k.dir / "steady_%03d.png").string();
        k.video = (k.dir / "steady.avi").string();
        k.flicker = (k.dir / "flicker_%03d.png").string();
        writeClip(clip.frames, k.input, 25);
        writeClip(clip.frames, k.steady, 25);
        writeClip(clip.frames, k.video, 25);
        std::vector<cv::Mat> noisy;
        for (size_t t = 0; t < clip.frames.size(); ++t) noisy.push_back(addSensorNoise(clip.frames[t], 12, t + 1));
        writeClip(noisy, k.flicker, 25);
        k.strokes = (k.dir / "strokes").string();
        fs::create_directories(k.strokes);
        for (int t = 0; t < 6; ++t) {
            std::ofstream out(impasto::strokeDumpPath(k.strokes, t));
            out << "id,layer,x,y\n";
            for (int id = t; id < t + 10; ++id) out << id << ",0," << id << ".5,3\n";  // one dies, one is born
        }
        return k;
    }();
    // Removed when the test program exits, after every test of the file has used them.
    static const struct Cleanup {
        fs::path dir;
        ~Cleanup() { fs::remove_all(dir); }
    } cleanup{c.dir};
    return c;
}

}  // namespace

TEST(CliEval, PrintsTheErrorTheFloorAndTheirRatio) {
    const auto r = runImpasto("eval '" + clips().input + "' '" + clips().flicker + "'");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("frames compared: 6"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("temporal warping error: "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("input floor: "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("error / floor: "), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("stroke survival"), std::string::npos);
}

TEST(CliEval, JsonHoldsTheSameAndStrokeStats) {
    const std::string json = (clips().dir / "report.json").string();
    const auto r = runImpasto("eval '" + clips().input + "' '" + clips().steady + "' --strokes '" + clips().strokes +
                              "' --json '" + json + "'");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("stroke survival: mean 0.9000, min 0.9000"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("births per frame: 1.00"), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(readFile(json));
    EXPECT_EQ(j["frames"], 6);
    EXPECT_EQ(j["per_frame"].size(), 5u);
    EXPECT_GE(j["temporal_warping_error"].get<double>(), 0.0);
    EXPECT_GT(j["input_floor"].get<double>(), 0.0);
    // The steady "painting" is a copy of the input: its error is the floor.
    EXPECT_NEAR(j["error_over_floor"].get<double>(), 1.0, 1e-9);
    EXPECT_DOUBLE_EQ(j["strokes"]["mean_survival"].get<double>(), 0.9);
    EXPECT_EQ(j["strokes"]["per_frame"].size(), 6u);
}

TEST(CliEval, FlickerScoresWorseThanSteady) {
    const std::string a = (clips().dir / "a.json").string(), b = (clips().dir / "b.json").string();
    ASSERT_EQ(runImpasto("eval '" + clips().input + "' '" + clips().steady + "' --json '" + a + "'").exitCode, 0);
    ASSERT_EQ(runImpasto("eval '" + clips().input + "' '" + clips().flicker + "' --json '" + b + "'").exitCode, 0);
    const auto ja = nlohmann::json::parse(readFile(a)), jb = nlohmann::json::parse(readFile(b));
    EXPECT_GT(jb["temporal_warping_error"].get<double>(), 3 * ja["temporal_warping_error"].get<double>());
}

TEST(CliEval, FramesLimitsTheComparison) {
    // A video output (MJPEG) against an image-sequence input: the codec's own noise counts as flicker.
    const auto r = runImpasto("eval '" + clips().input + "' '" + clips().video + "' --frames 3");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("frames compared: 3"), std::string::npos) << r.out;
    EXPECT_EQ(r.err, "");
}

TEST(CliEval, UsageErrorsExitTwoWithOneLine) {
    auto r = runImpasto("eval '" + clips().input + "'");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    r = runImpasto("eval '" + clips().input + "' '" + clips().steady + "' --frames -1");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    r = runImpasto("eval a b --bogus");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
}

TEST(CliEval, RuntimeErrorsExitOneWithOneLine) {
    const fs::path fake = clips().dir / "fake.mp4";
    std::ofstream(fake) << "not a video";
    auto r = runImpasto("eval '" + clips().input + "' '" + fake.string() + "'");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("not a video OpenCV/FFmpeg can open"), std::string::npos) << r.err;

    r = runImpasto("eval '" + clips().input + "' '" + clips().steady + "' --strokes '" + (clips().dir / "none").string() +
                   "'");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;

    r = runImpasto("eval '" + clips().input + "' '" + clips().steady + "' --json /no/such/folder/r.json");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

// --explain on a real curly painting: every part of the error is charged to a cause, the parts add up to
// the error the report gives, and each compared frame gets its picture.
TEST(CliEval, ExplainChargesTheWholeErrorToTheStrokesChanges) {
    const fs::path dir = freshDir("cli_eval_explain");
    const std::string painted = (dir / "painted_%03d.png").string(), strokes = (dir / "strokes").string();
    auto r = runImpasto("paint '" + clips().input + "' '" + painted + "' --quiet --dump-strokes " + impasto::testing::quoted(strokes));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    ASSERT_TRUE(fs::exists(impasto::strokeShapesPath(strokes, 5)));
    const fs::path json = dir / "explain.json", views = dir / "views";
    r = runImpasto("eval '" + clips().input + "' '" + painted + "' --strokes " + impasto::testing::quoted(strokes) + " --explain " +
                   impasto::testing::quoted(views) + " --json " + impasto::testing::quoted(json));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("where the error comes from (5 frames"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("  fading in "), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(readFile(json));
    ASSERT_TRUE(j.contains("explain"));
    EXPECT_EQ(j["explain"]["frames"], 5);
    double parts = 0, pixels = 0;
    for (const auto& [name, cause] : j["explain"]["causes"].items()) {
        parts += cause["error"].get<double>();
        pixels += cause["pixel_share"].get<double>();
        EXPECT_EQ(cause["per_frame"].size(), 5u) << name;
    }
    const double error = j["temporal_warping_error"].get<double>();
    EXPECT_GT(error, 0.0);
    EXPECT_NEAR(parts, error, 1e-6 * error + 1e-12);
    EXPECT_NEAR(pixels, 1.0, 1e-6);
    EXPECT_GT(j["explain"]["causes"]["kept"]["pixel_share"].get<double>(), 0.05);  // most strokes live on
    for (int t = 1; t <= 5; ++t) {
        char name[40];
        std::snprintf(name, sizeof name, "temporal_error_%05d.png", t);
        EXPECT_TRUE(fs::exists(views / name)) << name;
    }
    EXPECT_FALSE(fs::exists(views / "temporal_error_00000.png"));  // the first frame has nothing to compare
    fs::remove_all(dir);
}

TEST(CliEval, ExplainNeedsACurlyStrokeDump) {
    auto r = runImpasto("eval '" + clips().input + "' '" + clips().steady + "' --explain " +
                        impasto::testing::quoted(clips().dir / "views"));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("--explain needs --strokes"), std::string::npos) << r.err;
    r = runImpasto("eval '" + clips().input + "' '" + clips().steady + "' --strokes '" + clips().strokes +
                   "' --explain " + impasto::testing::quoted(clips().dir / "views"));  // anchors only, as an impressionist dump
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("holds no shapes_00000.csv"), std::string::npos) << r.err;
}
