// `impasto paint` on clips, run as a user would: a video in, a video (with its sound) or a
// sequence out, one stroke dump per frame, and a damaged input keeps what was painted.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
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

// --tracker and --boil mean something in the impressionist style too: boil jitters the drawn strokes of
// a still clip from frame to frame (and only then), and either tracker measures the motion strokes follow.
TEST(CliVideo, ImpressionistHonoursBoilAndTracker) {
    const fs::path dir = freshDir("impressionist_boil");
    const cv::Mat still = testing::loadPhoto("fruits.jpg", {160, 120});
    testing::writeClip({still, still, still}, (dir / "in_%02d.png").string(), 25.0);
    const auto paint = [&](const std::string& name, const std::string& options) {
        auto r = runImpasto("paint " + q(dir / "in_%02d.png") + " " + q(dir / (name + "_%02d.png")) +
                            " --style impressionist -q " + options);
        EXPECT_EQ(r.exitCode, 0) << options << ": " << r.err;
        std::vector<std::string> frames;
        for (int i = 0; i < 3; ++i) {
            char file[64];
            std::snprintf(file, sizeof file, "%s_%02d.png", name.c_str(), i);
            frames.push_back(readFile(dir / file));
        }
        return frames;
    };
    const auto steady = paint("steady", "");
    EXPECT_EQ(steady[1], steady[2]) << "a still clip paints the same frame again";
    const auto boiled = paint("boiled", "--boil 1.5");
    EXPECT_NE(boiled[1], boiled[2]) << "--boil jitters the strokes from frame to frame";
    EXPECT_NE(boiled[1], steady[1]);
    // On a slow pan the tracker measures the motion the strokes follow: another tracker, other positions.
    testing::CameraPath slow;
    slow.panPerFrame = {0.15, 0.1};
    slow.zoomPerFrame = 0;
    slow.rotationDegPerFrame = 0;
    testing::writeClip(testing::makeKnownMotionClip(testing::photoPath("fruits.jpg"), {160, 120}, 3, slow).frames,
                       (dir / "in_%02d.png").string(), 25.0);
    const auto klt = paint("klt", "--tracker klt"), sift = paint("sift", "--tracker sift");
    EXPECT_EQ(klt[0], sift[0]) << "the first frame has no motion to measure";
    EXPECT_NE(klt[2], sift[2]) << "--tracker is ignored";
    auto bad = runImpasto("paint " + q(dir / "in_%02d.png") + " " + q(dir / "x_%02d.png") +
                          " --style impressionist --tracker optical");
    EXPECT_EQ(bad.exitCode, 2) << bad.err;
    EXPECT_EQ(lineCount(bad.err), 1) << bad.err;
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

// Ordinary files as ffmpeg writes them: a container's frame count is an estimate (an AVI header that
// counts one frame more, Matroska and WebM whose only length is the longest stream's, the sound
// included), never a sign of damage. Every file paints all its frames at its own rate, exit 0.
struct OrdinaryVideo {
    const char* name;
    const char* rate;     // as ffmpeg takes it, and as ffprobe reports the painted video's rate
    const char* size;     // WxH, odd ones included
    const char* encode;   // ffmpeg's output options (codec, container's needs)
    double soundSeconds;  // a sine track this long (0: none): 3 s runs past the 30 pictures, 0.5 s ends first
};

class OrdinaryVideos : public ::testing::TestWithParam<OrdinaryVideo> {};

TEST_P(OrdinaryVideos, PaintEveryFrameAtTheirRateWithExitZero) {
    const OrdinaryVideo v = GetParam();
    const fs::path dir = freshDir(std::string("ordinary_") + v.name);
    std::string stem(v.name);
    std::replace(stem.begin(), stem.end(), '_', '.');
    const fs::path in = dir / stem;
    // The pictures end after 30 frames (trim), the sound runs on for its own length.
    std::string make = std::string("ffmpeg -v error -y -f lavfi -i testsrc=size=") + v.size + ":rate=" + v.rate +
                       ",trim=end_frame=30" +
                       (v.soundSeconds > 0 ? " -f lavfi -i sine=frequency=440:duration=" + std::to_string(v.soundSeconds)
                                           : std::string()) +
                       " " + v.encode + " " + q(in);
    ASSERT_EQ(std::system(make.c_str()), 0) << make;
    auto r = runImpasto("paint " + q(in) + " " + q(dir / "out.mp4") + " --size 96x72 -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "");
    EXPECT_EQ(countFrames(dir / "out.mp4"), 30);
    const std::string probe = "ffprobe -v error -select_streams v:0 -show_entries stream=r_frame_rate -of csv=p=0 " +
                              q(dir / "out.mp4") + " > " + q(dir / "rate.txt");
    ASSERT_EQ(std::system(probe.c_str()), 0);
    std::string rate = readFile(dir / "rate.txt");
    rate.erase(rate.find_last_not_of(" \n") + 1);
    auto value = [](const std::string& r) {
        const size_t slash = r.find('/');
        return slash == std::string::npos ? std::stod(r) : std::stod(r.substr(0, slash)) / std::stod(r.substr(slash + 1));
    };
    EXPECT_NEAR(value(rate), value(v.rate), 0.01) << "painted at " << rate << ", the input is " << v.rate;
    if (v.soundSeconds > 0) {
        const std::string sound = "ffprobe -v error -select_streams a -show_entries stream=codec_type -of csv=p=0 " +
                                  q(dir / "out.mp4") + " > " + q(dir / "sound.txt");
        ASSERT_EQ(std::system(sound.c_str()), 0);
        EXPECT_EQ(readFile(dir / "sound.txt").rfind("audio", 0), 0u) << "the sound track was dropped";
    }
    fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Ffmpeg, OrdinaryVideos,
    ::testing::Values(OrdinaryVideo{"mpeg4_avi", "25", "320x240", "-c:v mpeg4", 0},
                      OrdinaryVideo{"mpeg4_sound_avi", "25", "320x240", "-c:v mpeg4 -c:a libmp3lame", 3},
                      OrdinaryVideo{"mjpeg_avi", "30000/1001", "321x241", "-c:v mjpeg -pix_fmt yuvj422p", 0},
                      OrdinaryVideo{"h264_bframes_mp4", "30000/1001", "320x240",
                                    "-c:v libx264 -bf 3 -pix_fmt yuv420p -c:a aac", 3},
                      OrdinaryVideo{"h264_short_sound_mov", "25", "322x242", "-c:v libx264 -bf 2 -pix_fmt yuv420p -c:a aac",
                                    0.5},
                      OrdinaryVideo{"vp9_webm", "25", "320x240", "-c:v libvpx-vp9 -deadline realtime -cpu-used 8", 0},
                      OrdinaryVideo{"vp9_sound_webm", "30000/1001", "320x240",
                                    "-c:v libvpx-vp9 -deadline realtime -cpu-used 8 -c:a libopus", 3},
                      OrdinaryVideo{"prores_mov", "25", "320x240", "-c:v prores_ks -c:a pcm_s16le", 3},
                      OrdinaryVideo{"ffv1_sound_mkv", "30000/1001", "321x241", "-c:v ffv1 -c:a flac", 3},
                      OrdinaryVideo{"mpeg4_mkv", "25", "320x240", "-c:v mpeg4", 0}),
    [](const auto& info) { return std::string(info.param.name); });

// Cut short, each container the way users meet it: the frames before the cut are painted and kept, and
// the one line says how many and what FFmpeg found, even where its decoder threads report the damage
// frames later (mpeg4).
class TruncatedVideos : public ::testing::TestWithParam<const char*> {};

TEST_P(TruncatedVideos, KeepThePaintedFramesWithOneLine) {
    const std::string name = GetParam();
    const fs::path dir = freshDir("truncated_" + name.substr(name.find('.') + 1));
    const std::string codec = name == "clip.avi" ? "-c:v mpeg4" : name == "clip.mkv" ? "-c:v ffv1" : "-c:v mjpeg";
    const std::string make = "ffmpeg -v error -y -f lavfi -i testsrc=size=320x240:rate=25,trim=end_frame=30 " + codec +
                             " " + q(dir / name);
    ASSERT_EQ(std::system(make.c_str()), 0) << make;
    const std::string bytes = readFile(dir / name);
    { std::ofstream(dir / ("cut_" + name), std::ios::binary) << bytes.substr(0, bytes.size() * 6 / 10); }
    auto r = runImpasto("paint " + q(dir / ("cut_" + name)) + " " + q(dir / "out.mp4") + " --size 96x72 -q");
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("truncated or corrupt"), std::string::npos) << r.err;
    const int painted = countFrames(dir / "out.mp4");
    EXPECT_GT(painted, 5);
    EXPECT_LT(painted, 30);
    EXPECT_NE(r.err.find(std::to_string(painted) + " painted frame"), std::string::npos) << r.err;
    fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Ffmpeg, TruncatedVideos, ::testing::Values("clip.avi", "clip.mkv", "mjpeg.avi"),
                         [](const auto& info) {
                             std::string n = info.param;
                             std::replace(n.begin(), n.end(), '.', '_');
                             return n;
                         });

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
