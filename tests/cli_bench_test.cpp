// `impasto bench` run as a user would: a table on stdout, the JSON (the DESIGN.md timings schema per run plus
// the benchmark's figures) and a chart per size; bad options are one-line usage errors.
#include <algorithm>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/gpu_test.hpp"
#include "support/known_motion.hpp"
#include "support/run_cli.hpp"

namespace impasto {
namespace {

namespace fs = std::filesystem;
using testing::freshDir;
using testing::lineCount;
using testing::readFile;
using testing::runImpasto;

std::string q(const fs::path& p) { return testing::quoted(p); }

TEST(CliBench, WritesTheTableJsonAndAChartPerSize) {
    const fs::path dir = freshDir("bench");
    auto r = runImpasto("bench " + q(testing::photoPath("vtest.avi")) + " --known-motion " +
                        q(testing::photoPath("fruits.jpg")) + " --size 160x120 --size 192x144 --frames 2 --warmup 1 " +
                        "--peers off --quiet --json " + q(dir / "b.json") + " --svg " + q(dir / "b.svg"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_NE(r.out.find("paint/raw"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("GPU stages (every timestamped pass)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("overlapped (the command line's clip schedule)"), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(readFile(dir / "b.json"));
    EXPECT_FALSE(j["device"].get<std::string>().empty());
    const std::string type = j["device_type"];
    EXPECT_TRUE(type == "cpu" || type == "discrete_gpu" || type == "integrated_gpu" || type == "virtual_gpu" ||
                type == "other") << type;
    ASSERT_EQ(j["runs"].size(), 8u) << "2 clips x 2 sizes x 2 styles";
    for (const auto& run : j["runs"]) {
        EXPECT_EQ(run["frames"].size(), 2u);
        for (const char* stage : {"painting", "total"}) {
            const double median = run["summary"]["median_ms"][stage], lo = run["summary"]["min_ms"][stage],
                         hi = run["summary"]["max_ms"][stage];
            EXPECT_GT(median, 0.0) << stage;
            EXPECT_LE(lo, median);
            EXPECT_GE(hi, median);
        }
        EXPECT_GT(run["strokes_per_frame"]["median"].get<double>(), 0.0);
        // A curly stroke is one quad or more; an impressionist one a quad, unless later ones hide it (a CPU
        // driver draws only the rest: ImpressionistParams::hiddenStrokesOn).
        const double quads = run["quads_per_frame"]["median"], strokes = run["strokes_per_frame"]["median"];
        if (run["style"] == "curly") {
            EXPECT_GE(quads, strokes);
        } else if (type == "cpu") {
            EXPECT_LT(quads, 0.9 * strokes);
        } else {
            EXPECT_EQ(quads, strokes);
        }
        EXPECT_GT(run["fragments_per_frame"]["median"].get<double>(),
                  double(run["width"].get<int>() * run["height"].get<int>())) << "every pixel is shaded at least once";
        EXPECT_GT(run["raw_draw_ms"].get<double>(), 0.0);
        EXPECT_GT(run["painting_vs_raw"].get<double>(), 0.0);
        // The GPU stages: per frame the sum of its timestamped passes: the painting and the tensor field
        // (both made of passes alone) and the readback copies. A CPU driver's fields are made by the
        // host (HostTensorField): no field pass runs, and the stage is the host's time.
        const bool hostFields = type == "cpu";
        std::vector<double> gpuPerFrame;
        for (const auto& frame : run["frames"]) {
            double sum = 0;
            for (const auto& [pass, ms] : frame["gpu_passes_ms"].items()) sum += ms.get<double>();
            EXPECT_GE(sum, frame["stages_ms"]["painting"].get<double>());
            if (hostFields) {
                for (const char* pass : {"luminance", "gaussian_blur", "sobel_tensor", "pyramid_pull", "pyramid_push"})
                    EXPECT_FALSE(frame["gpu_passes_ms"].contains(pass)) << pass;
                EXPECT_GT(frame["stages_ms"]["tensor_field"].get<double>(), 0.0);
            } else {
                EXPECT_TRUE(frame["gpu_passes_ms"].contains("sobel_tensor"));
                EXPECT_GE(sum * (1 + 1e-12), frame["stages_ms"]["painting"].get<double>() +
                                                 frame["stages_ms"]["tensor_field"].get<double>());
            }
            gpuPerFrame.push_back(sum);
        }
        std::sort(gpuPerFrame.begin(), gpuPerFrame.end());
        const double gpuMedian = run["gpu_stages_ms"]["median"];
        EXPECT_NEAR(gpuMedian, 0.5 * (gpuPerFrame.front() + gpuPerFrame.back()), 1e-6) << "two frames: their mean";
        EXPECT_DOUBLE_EQ(run["gpu_stages_ms"]["min"].get<double>(), gpuPerFrame.front());
        EXPECT_DOUBLE_EQ(run["gpu_stages_ms"]["max"].get<double>(), gpuPerFrame.back());
        EXPECT_NEAR(run["gpu_stages_fps"].get<double>(), 1000.0 / gpuMedian, 1e-6);
        if (run["style"] == "curly") {  // the cheapest textured brush on the same quads
            EXPECT_GT(run["mask_draw_ms"].get<double>(), 0.0);
            EXPECT_GT(run["mask_vs_raw"].get<double>(), 0.0);
        } else {
            EXPECT_FALSE(run.contains("mask_draw_ms")) << "straight strokes have no brush to fetch";
        }
        EXPECT_GT(run["overlapped_ms"].get<double>(), 0.0) << "the clip schedule's frame time";
        EXPECT_GT(run["ms_per_megapixel"].get<double>(), 0.0);
        EXPECT_GT(run["warping_error"].get<double>(), 0.0);
        EXPECT_TRUE(run["peers"].empty());
    }
    for (const char* svg : {"b_160x120.svg", "b_192x144.svg"}) {
        const std::string text = readFile(dir / svg);
        EXPECT_EQ(text.rfind("<svg", 0), 0u) << svg;
        EXPECT_NE(text.find("impressionist"), std::string::npos) << svg;
    }
}

TEST(CliBench, PeersRunOnTheSameFrames) {
    const fs::path dir = freshDir("bench_peers");
    auto r = runImpasto("bench " + q(testing::photoPath("tree.avi")) + " --style curly --size 96x72 --frames 2 " +
                        "--warmup 0 --peer-frames 2 --quiet --json " + q(dir / "b.json"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = nlohmann::json::parse(readFile(dir / "b.json"));
    ASSERT_EQ(j["runs"].size(), 1u);
    const auto& peers = j["runs"][0]["peers"];
    ASSERT_EQ(peers.size(), 3u);
    for (const auto& p : peers) {
        if (p.contains("skipped")) continue;  // gmic may be missing on a machine without it
        EXPECT_GT(p["ms_per_frame"].get<double>(), 0.0) << p.dump();
        EXPECT_GT(p["times_slower_than_ours"].get<double>(), 0.0) << p.dump();
        EXPECT_GT(p["warping_error"].get<double>(), 0.0) << p.dump();
    }
}

// One contract for every command that reads frames: bench takes every input form paint takes (an image,
// a video, a printf pattern, a folder), through the same reader, and fails on a missing one the same way.
TEST(CliBench, TakesEveryInputFormPaintTakes) {
    const fs::path dir = freshDir("bench_inputs");
    fs::create_directories(dir / "frames");
    const std::vector<cv::Mat> frames =
        testing::makeKnownMotionClip(testing::photoPath("fruits.jpg"), {96, 72}, 3).frames;
    testing::writeClip(frames, (dir / "frames" / "f_%05d.png").string(), 25.0);
    testing::writeClip(frames, (dir / "clip.avi").string(), 25.0);
    for (const fs::path& input : {dir / "frames" / "f_%05d.png", dir / "frames", dir / "frames" / "f_00001.png",
                                  dir / "clip.avi"}) {
        auto r = runImpasto("bench " + q(input) + " --style impressionist --size 96x72 --frames 2 --warmup 0 "
                            "--peers off --quiet --json " + q(dir / "b.json"));
        ASSERT_EQ(r.exitCode, 0) << input << ": " << r.err;
        const auto j = nlohmann::json::parse(readFile(dir / "b.json"));
        ASSERT_EQ(j["runs"].size(), 1u) << input;
        EXPECT_EQ(j["runs"][0]["frames"].size(), 2u) << input;
    }
    const std::string missing = q(dir / "none" / "f_%05d.png");
    auto bench = runImpasto("bench " + missing + " --quiet"), paint = runImpasto("paint " + missing + " " + q(dir / "o.mp4"));
    EXPECT_EQ(bench.exitCode, 1) << bench.err;
    EXPECT_EQ(lineCount(bench.err), 1) << bench.err;
    EXPECT_EQ(bench.err, paint.err);
}

// A parameter file applies to both styles' presets, as paint's does to its preset: here, which side
// deals with the impressionist strokes that later ones hide (the GPU draws every one).
TEST(CliBench, TakesAParameterFile) {
    const fs::path dir = freshDir("bench_config");
    std::ofstream(dir / "all.json") << R"({"impressionist": {"hiddenStrokesOn": "gpu"}})";
    std::ofstream(dir / "visible.json") << R"({"impressionist": {"hiddenStrokesOn": "cpu"}})";
    std::vector<double> quads, strokes;
    for (const char* config : {"all.json", "visible.json"}) {
        auto r = runImpasto("bench " + q(testing::photoPath("tree.avi")) + " --style impressionist --size 160x120 " +
                            "--frames 2 --warmup 0 --peers off --quiet --config " + q(dir / config) + " --json " +
                            q(dir / "b.json"));
        ASSERT_EQ(r.exitCode, 0) << config << ": " << r.err;
        const auto j = nlohmann::json::parse(readFile(dir / "b.json"));
        ASSERT_EQ(j["runs"].size(), 1u);
        quads.push_back(j["runs"][0]["quads_per_frame"]["median"]);
        strokes.push_back(j["runs"][0]["strokes_per_frame"]["median"]);
    }
    EXPECT_EQ(strokes[0], strokes[1]);
    EXPECT_EQ(quads[0], strokes[0]);
    EXPECT_LT(quads[1], 0.9 * strokes[1]);
}

TEST(CliBench, BadOptionsAreOneLineUsageErrors) {
    const std::string clip = q(testing::photoPath("tree.avi"));
    for (const std::string args : {" --size 0x0", " --style cubist", " --frames 0", " --peers maybe", " --warmup -1",
                                   " --config /no/such/params.json"}) {
        auto r = runImpasto("bench " + clip + args);
        EXPECT_EQ(r.exitCode, 2) << args << ": " << r.err;
        EXPECT_EQ(lineCount(r.err), 1) << args << ": " << r.err;
    }
    auto missing = runImpasto("bench /no/such/clip.mp4");
    EXPECT_EQ(missing.exitCode, 1) << missing.err;
    EXPECT_NE(missing.err.find("no such file"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace impasto
