// `impasto paint` on clips, run as a user would: a video in, a video (with its sound) or a
// sequence out, one stroke dump per frame, and a damaged input keeps what was painted.
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/video_io.hpp"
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

int countFrames(const fs::path& video) {
    auto source = FrameSource::open(video.string());
    cv::Mat f;
    int n = 0;
    while (source->read(f)) ++n;
    return n;
}

TEST(CliVideo, PaintsAVideoWithDumpsPerFrameAndTimings) {
    fs::path dir = freshDir("video");
    auto r = runImpasto("paint " + q(testing::photoPath("tree.avi")) + " " + q(dir / "out.mp4") +
                        " --frames 6 --size 240x180 --dump-strokes " + q(dir / "strokes") + " --timings " +
                        q(dir / "t.json") + " --debug-dir " + q(dir / "dbg"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
    EXPECT_EQ(countFrames(dir / "out.mp4"), 6);
    for (int i = 0; i < 6; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "strokes_%05d.csv", i);
        EXPECT_EQ(readFile(dir / "strokes" / name).rfind("id,layer,x,y\n", 0), 0u) << name;
    }
    auto j = nlohmann::json::parse(readFile(dir / "t.json"));
    ASSERT_EQ(j["frames"].size(), 6u);
    EXPECT_GT(j["summary"]["median_ms"]["tracking"].get<double>(), 0.0);
    for (const char* png : {"matches.png", "anchors_warped.png", "warp_mesh.png", "tensor_field.png"})
        EXPECT_TRUE(fs::exists(dir / "dbg" / png)) << png;
    // And the eval command reads what paint wrote.
    auto e = runImpasto("eval " + q(testing::photoPath("tree.avi")) + " " + q(dir / "out.mp4") + " --frames 6 --strokes " +
                        q(dir / "strokes"));
    EXPECT_EQ(e.exitCode, 0) << e.err;
    EXPECT_NE(e.out.find("survival"), std::string::npos) << e.out;
}

// The impressionist style through the same contract: dumps hold the centres (`id,layer,x,y`, layer 0),
// ids carry over between frames, the timings name its stages, and --debug-dir has Fig. 1-2's views.
TEST(CliVideo, PaintsImpressionistWithTheSameContract) {
    fs::path dir = freshDir("impressionist");
    auto r = runImpasto("paint " + q(testing::photoPath("vtest.avi")) + " " + q(dir / "out.mp4") +
                        " --style impressionist --frames 4 --size 200x150 --dump-strokes " + q(dir / "strokes") +
                        " --timings " + q(dir / "t.json") + " --debug-dir " + q(dir / "dbg"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
    EXPECT_EQ(countFrames(dir / "out.mp4"), 4);
    std::vector<std::set<long>> ids(4);
    for (int i = 0; i < 4; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "strokes_%05d.csv", i);
        std::istringstream lines(readFile(dir / "strokes" / name));
        std::string line;
        std::getline(lines, line);
        EXPECT_EQ(line, "id,layer,x,y") << name;
        while (std::getline(lines, line)) {
            long id;
            int layer;
            double x, y;
            ASSERT_EQ(std::sscanf(line.c_str(), "%ld,%d,%lf,%lf", &id, &layer, &x, &y), 4) << line;
            EXPECT_EQ(layer, 0);
            EXPECT_TRUE(x >= 0 && x < 200 && y >= 0 && y < 150) << line;
            ids[size_t(i)].insert(id);
        }
    }
    EXPECT_EQ(ids[0].size(), 100u * 75u) << "a stroke every 2 px";
    size_t kept = 0;
    for (long id : ids[0]) kept += ids[1].count(id);
    EXPECT_GT(double(kept), 0.95 * double(ids[0].size())) << "strokes carried over by the flow";
    auto j = nlohmann::json::parse(readFile(dir / "t.json"));
    ASSERT_EQ(j["frames"].size(), 4u);
    EXPECT_EQ(j["style"], "impressionist");
    for (const char* stage : {"flow", "triangulation", "clipping", "orientation", "colour", "painting"})
        EXPECT_TRUE(j["summary"]["median_ms"].contains(stage)) << stage;
    EXPECT_GT(j["summary"]["median_ms"]["flow"].get<double>(), 0.0);
    for (const char* png : {"edges.png", "strokes_unclipped.png", "strokes_clipped.png", "orientation_field.png"})
        EXPECT_TRUE(fs::exists(dir / "dbg" / png)) << png;
}

TEST(CliVideo, WritesAnImageSequenceAndRefusesASingleImageForAClip) {
    fs::path dir = freshDir("sequence");
    auto r = runImpasto("paint " + q(testing::photoPath("vtest.avi")) + " " + q(dir / "f_%03d.png") +
                        " --frames 3 --size 192x144 -q --coherence off");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    for (const char* f : {"f_000.png", "f_001.png", "f_002.png"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
    auto bad = runImpasto("paint " + q(testing::photoPath("vtest.avi")) + " " + q(dir / "one.png"));
    EXPECT_EQ(bad.exitCode, 2) << bad.err;
    EXPECT_EQ(lineCount(bad.err), 1) << bad.err;
    EXPECT_FALSE(fs::exists(dir / "one.png"));
}

TEST(CliVideo, ATruncatedVideoKeepsThePaintedFramesAndSaysHowMany) {
    fs::path dir = freshDir("truncated");
    // An AVI (MJPEG) cut at 60% of its bytes: the frames before the cut still decode.
    std::vector<cv::Mat> frames =
        testing::makeKnownMotionClip(testing::photoPath("fruits.jpg"), {160, 120}, 20).frames;
    testing::writeClip(frames, (dir / "clip.avi").string(), 10.0);
    std::string bytes = readFile(dir / "clip.avi");
    { std::ofstream(dir / "cut.avi", std::ios::binary) << bytes.substr(0, bytes.size() * 6 / 10); }
    auto r = runImpasto("paint " + q(dir / "cut.avi") + " " + q(dir / "out.avi") + " -q");
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("ended after"), std::string::npos) << r.err;
    int painted = countFrames(dir / "out.avi");
    EXPECT_GT(painted, 5);
    EXPECT_LT(painted, 20);
    EXPECT_NE(r.err.find(std::to_string(painted) + " painted frame"), std::string::npos) << r.err;
}

TEST(CliVideo, KeepsTheSoundTrack) {
    if (!fs::exists("/usr/bin/ffmpeg")) GTEST_SKIP() << "ffmpeg is not installed (tests/install_deps.sh installs it)";
    fs::path dir = freshDir("sound");
    std::string make = "ffmpeg -v error -y -f lavfi -i testsrc=size=160x120:rate=10 -f lavfi -i sine=frequency=440 "
                       "-t 1 -c:v libx264 -pix_fmt yuv420p -c:a aac -shortest " + q(dir / "in.mp4");
    ASSERT_EQ(std::system(make.c_str()), 0);
    auto r = runImpasto("paint " + q(dir / "in.mp4") + " " + q(dir / "out.mp4") + " -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::string probe = "ffprobe -v error -select_streams a -show_entries stream=codec_type -of csv=p=0 " +
                        q(dir / "out.mp4") + " > " + q(dir / "probe.txt");
    ASSERT_EQ(std::system(probe.c_str()), 0);
    EXPECT_NE(readFile(dir / "probe.txt").find("audio"), std::string::npos);
}

TEST(CliVideo, BadClipInputsFailWithOneLine) {
    fs::path dir = freshDir("badclips");
    { std::ofstream(dir / "text.mp4") << "not a video at all"; }
    fs::create_directories(dir / "empty");
    for (const std::string& in : {(dir / "text.mp4").string(), (dir / "empty").string(), (dir / "none_%04d.png").string()}) {
        auto r = runImpasto("paint " + q(in) + " " + q(dir / "o.mp4"));
        EXPECT_NE(r.exitCode, 0) << in;
        EXPECT_EQ(lineCount(r.err), 1) << in << ": " << r.err;
        EXPECT_FALSE(fs::exists(dir / "o.mp4"));
    }
    auto r = runImpasto("paint " + q(testing::photoPath("tree.avi")) + " " + q(dir / "o.mp4") + " --tracker orb");
    EXPECT_EQ(r.exitCode, 2) << r.err;
}

}  // namespace
}  // namespace impasto
