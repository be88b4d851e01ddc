// Video I/O: clips written and read back through every kind of source and sink, the error messages users see
// for files that are not videos, damaged videos that end early, atomic outputs, and the sound carried over.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <unistd.h>

#include "base/error.hpp"
#include "eval/image_metrics.hpp"
#include "io/audio_mux.hpp"
#include "io/image_io.hpp"
#include "io/image_sequence.hpp"
#include "io/subprocess.hpp"
#include "io/video_io.hpp"
#include "support/known_motion.hpp"

namespace fs = std::filesystem;
using namespace impasto;

namespace {

const std::string kData = "/usr/share/doc/opencv-doc/examples/data/";

class VideoIoTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() / ("impasto-video-" + std::to_string(::getpid()) + "-" + info->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string path(const std::string& name) const { return (dir_ / name).string(); }

    std::vector<std::string> listing(const fs::path& d) const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(d)) names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }

    // The same 12 frames for every round trip: a camera panning, zooming and rolling over fruits.jpg.
    static const std::vector<cv::Mat>& clip() {
        static const std::vector<cv::Mat> frames =
            impasto::testing::makeKnownMotionClip(kData + "fruits.jpg", {320, 240}, 12).frames;
        return frames;
    }

    static std::vector<cv::Mat> readAll(FrameSource& source) {
        std::vector<cv::Mat> frames;
        cv::Mat f;
        while (source.read(f)) frames.push_back(f.clone());
        return frames;
    }

    static void writeText(const std::string& p, const std::string& text) {
        std::ofstream out(p, std::ios::binary);
        out << text;
    }

    static std::string readBytes(const std::string& p) {
        std::ifstream in(p, std::ios::binary);
        return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    }

    // The message of the Error that f throws, or "" when it throws none.
    template <class F>
    static std::string errorOf(F&& f) {
        try {
            f();
        } catch (const Error& e) {
            return e.what();
        }
        return "";
    }

    fs::path dir_;
};

void expectRoundTrip(const std::vector<cv::Mat>& original, FrameSource& source, double maxMeanAbsDiff) {
    const VideoInfo info = source.info();
    EXPECT_EQ(info.width, 320);
    EXPECT_EQ(info.height, 240);
    EXPECT_NEAR(info.fps, 25.0, 0.01);
    cv::Mat f;
    int n = 0;
    while (source.read(f)) {
        ASSERT_LT(size_t(n), original.size());
        ASSERT_EQ(f.type(), CV_8UC3);
        EXPECT_LE(meanAbsoluteDifference(f, original[size_t(n)]), maxMeanAbsDiff) << "frame " << n;
        ++n;
    }
    EXPECT_EQ(n, int(original.size()));
    EXPECT_EQ(source.framesRead(), n);
    EXPECT_FALSE(source.endedEarly());
}

}  // namespace

TEST(VideoPaths, KindsFollowTheName) {
    EXPECT_TRUE(isVideoPath("a/b.mp4"));
    EXPECT_TRUE(isVideoPath("CLIP.MKV"));
    EXPECT_TRUE(isVideoPath("x.webm"));
    EXPECT_FALSE(isVideoPath("x.png"));
    EXPECT_FALSE(isVideoPath("mp4"));
    EXPECT_TRUE(isSequencePattern("frames/f_%05d.png"));
    EXPECT_TRUE(isSequencePattern("f%d.jpg"));
    EXPECT_FALSE(isSequencePattern("f%%d.jpg"));
    EXPECT_FALSE(isSequencePattern("f%s.jpg"));
    EXPECT_FALSE(isSequencePattern("plain.png"));
    EXPECT_EQ(formatSequencePath("frames/f_%05d.png", 42), "frames/f_00042.png");
    EXPECT_EQ(formatSequencePath("f%d_100%%.png", 7), "f7_100%.png");
    EXPECT_TRUE(naturalLess("f2.png", "f10.png"));
    EXPECT_FALSE(naturalLess("f10.png", "f2.png"));
    EXPECT_TRUE(naturalLess("a.png", "b.png"));
}

TEST_F(VideoIoTest, Mp4RoundTripKeepsCountSizeRateAndLooks) {
    impasto::testing::writeClip(clip(), path("clip.mp4"), 25);
    auto source = FrameSource::open(path("clip.mp4"));
    EXPECT_EQ(source->info().frameCount, 12);
    expectRoundTrip(clip(), *source, 6.0);
}

TEST_F(VideoIoTest, AviRoundTripUsesMotionJpeg) {
    VideoInfo info;
    info.width = 320;
    info.height = 240;
    auto sink = FrameSink::create(path("clip.avi"), info);
    EXPECT_EQ(sink->codec(), "MJPG");
    for (const auto& f : clip()) sink->write(f);
    sink->finish();
    EXPECT_EQ(sink->framesWritten(), 12);
    auto source = FrameSource::open(path("clip.avi"));
    expectRoundTrip(clip(), *source, 6.0);
}

TEST_F(VideoIoTest, PngSequenceRoundTripIsExact) {
    impasto::testing::writeClip(clip(), path("f_%05d.png"), 25);
    EXPECT_TRUE(fs::exists(path("f_00000.png")));
    EXPECT_TRUE(fs::exists(path("f_00011.png")));
    auto source = FrameSource::open(path("f_%05d.png"));
    EXPECT_EQ(source->info().frameCount, 12);
    expectRoundTrip(clip(), *source, 0.0);
}

TEST_F(VideoIoTest, PatternStartsAtOneOrAtTheSmallestNumberFound) {
    for (int i = 1; i <= 3; ++i) writeImageAtomic(path("a_" + std::to_string(i) + ".png"), clip()[size_t(i)]);
    for (int i = 7; i <= 8; ++i) writeImageAtomic(formatSequencePath(path("b_%03d.png"), i), clip()[size_t(i)]);
    writeImageAtomic(path("b_10.png"), clip()[0]);  // another width: not one of b_%03d's names

    auto a = FrameSource::open(path("a_%d.png"));
    const auto framesA = readAll(*a);
    ASSERT_EQ(framesA.size(), 3u);
    EXPECT_EQ(meanAbsoluteDifference(framesA[0], clip()[1]), 0.0);

    auto b = FrameSource::open(path("b_%03d.png"));
    const auto framesB = readAll(*b);
    ASSERT_EQ(framesB.size(), 2u);
    EXPECT_EQ(meanAbsoluteDifference(framesB[1], clip()[8]), 0.0);

    EXPECT_NE(errorOf([&] { FrameSource::open(path("c_%04d.png")); }).find("no files match the pattern"),
              std::string::npos);
}

TEST_F(VideoIoTest, FolderIsReadInNaturalOrderSkippingOtherFiles) {
    fs::create_directories(dir_ / "frames");
    writeImageAtomic((dir_ / "frames" / "f2.png").string(), clip()[2]);
    writeImageAtomic((dir_ / "frames" / "f10.png").string(), clip()[10]);
    writeImageAtomic((dir_ / "frames" / "f1.png").string(), clip()[1]);
    writeText((dir_ / "frames" / "notes.txt").string(), "not a frame");
    writeImageAtomic((dir_ / "frames" / ".hidden.png").string(), clip()[0]);
    auto source = FrameSource::open((dir_ / "frames").string());
    EXPECT_EQ(source->info().frameCount, 3);
    const auto frames = readAll(*source);
    ASSERT_EQ(frames.size(), 3u);
    EXPECT_EQ(meanAbsoluteDifference(frames[0], clip()[1]), 0.0);
    EXPECT_EQ(meanAbsoluteDifference(frames[1], clip()[2]), 0.0);
    EXPECT_EQ(meanAbsoluteDifference(frames[2], clip()[10]), 0.0);
}

TEST_F(VideoIoTest, StillImageIsOneFrame) {
    auto source = FrameSource::open(kData + "baboon.jpg");
    EXPECT_EQ(source->info().frameCount, 1);
    EXPECT_EQ(readAll(*source).size(), 1u);
}

TEST_F(VideoIoTest, RealVideoOpensWithItsRateAndSize) {
    auto source = FrameSource::open(kData + "vtest.avi");
    const VideoInfo info = source->info();
    EXPECT_EQ(info.width, 768);
    EXPECT_EQ(info.height, 576);
    EXPECT_NEAR(info.fps, 10.0, 0.01);
    EXPECT_GT(info.frameCount, 100);
    EXPECT_FALSE(info.hasAudio);
    cv::Mat f;
    for (int i = 0; i < 3; ++i) ASSERT_TRUE(source->read(f));
    EXPECT_EQ(f.type(), CV_8UC3);
}

TEST_F(VideoIoTest, VideoFramesComeBackInRgbOrder) {
    std::vector<cv::Mat> red(3, cv::Mat(64, 64, CV_8UC3, cv::Scalar(230, 20, 20)));
    impasto::testing::writeClip(red, path("red.avi"), 25);
    auto source = FrameSource::open(path("red.avi"));
    cv::Mat f;
    ASSERT_TRUE(source->read(f));
    const cv::Scalar mean = cv::mean(f);
    EXPECT_GT(mean[0], 200);
    EXPECT_LT(mean[2], 50);
}

TEST_F(VideoIoTest, OddSizesLoseTheirLastColumnAndRowInAVideo) {
    const cv::Mat odd = clip()[0](cv::Rect(0, 0, 161, 121)).clone();
    impasto::testing::writeClip({odd, odd}, path("odd.avi"), 25);
    auto source = FrameSource::open(path("odd.avi"));
    EXPECT_EQ(source->info().width, 160);
    EXPECT_EQ(source->info().height, 120);
    cv::Mat f;
    ASSERT_TRUE(source->read(f));
    EXPECT_LT(meanAbsoluteDifference(f, odd(cv::Rect(0, 0, 160, 120))), 6.0);  // cropped, not rescaled
}

TEST_F(VideoIoTest, TextNamedMp4IsNotAVideo) {
    writeText(path("fake.mp4"), "this is not a video\n");
    const std::string e = errorOf([&] { FrameSource::open(path("fake.mp4")); });
    EXPECT_NE(e.find("cannot read '" + path("fake.mp4") + "': not a video OpenCV/FFmpeg can open"), std::string::npos)
        << e;
    EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST_F(VideoIoTest, EmptyMp4IsNotAVideo) {
    writeText(path("empty.mp4"), "");
    const std::string e = errorOf([&] { FrameSource::open(path("empty.mp4")); });
    EXPECT_NE(e.find("'" + path("empty.mp4") + "': not a video OpenCV/FFmpeg can open"), std::string::npos) << e;
}

TEST_F(VideoIoTest, MissingFilesAndEmptyFoldersAreNamed) {
    EXPECT_NE(errorOf([&] { FrameSource::open(path("nope.mp4")); }).find("nope.mp4': no such file"), std::string::npos);
    fs::create_directories(dir_ / "empty");
    writeText((dir_ / "empty" / "readme.txt").string(), "no images here");
    EXPECT_NE(errorOf([&] { FrameSource::open((dir_ / "empty").string()); }).find("the folder holds no images"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { FrameSource::open(path("missing/f_%03d.png")); }).find("does not exist"),
              std::string::npos);
}

TEST_F(VideoIoTest, FolderWithMixedSizesNamesTheFrame) {
    fs::create_directories(dir_ / "mixed");
    writeImageAtomic((dir_ / "mixed" / "f0.png").string(), clip()[0]);
    writeImageAtomic((dir_ / "mixed" / "f1.png").string(), clip()[1]);
    writeImageAtomic((dir_ / "mixed" / "f2.png").string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(9)));
    auto source = FrameSource::open((dir_ / "mixed").string());
    cv::Mat f;
    ASSERT_TRUE(source->read(f));
    ASSERT_TRUE(source->read(f));
    const std::string e = errorOf([&] { source->read(f); });
    EXPECT_NE(e.find("frame 2 of '" + (dir_ / "mixed").string() + "'"), std::string::npos) << e;
    EXPECT_NE(e.find("is 640x480, expected 320x240"), std::string::npos) << e;
}

TEST_F(VideoIoTest, TruncatedVideoEndsEarlyWithoutCrashing) {
    std::vector<cv::Mat> frames;
    for (int i = 0; i < 20; ++i) frames.push_back(clip()[size_t(i % 12)]);
    impasto::testing::writeClip(frames, path("whole.avi"), 25);
    const std::string bytes = readBytes(path("whole.avi"));
    writeText(path("cut.avi"), bytes.substr(0, bytes.size() * 6 / 10));

    auto source = FrameSource::open(path("cut.avi"));
    const auto read = readAll(*source);
    EXPECT_GT(read.size(), 5u);
    EXPECT_LT(read.size(), 20u);
    cv::Mat f;
    EXPECT_FALSE(source->read(f));  // stays at the end
}

TEST_F(VideoIoTest, SinkWithoutFinishLeavesNothingAndKeepsTheOldOutput) {
    VideoInfo info;
    info.width = 320;
    info.height = 240;
    {
        auto sink = FrameSink::create(path("new.mp4"), info);
        for (int i = 0; i < 3; ++i) sink->write(clip()[size_t(i)]);
    }
    EXPECT_TRUE(listing(dir_).empty());

    writeText(path("old.mp4"), "the previous output");
    {
        auto sink = FrameSink::create(path("old.mp4"), info);
        for (int i = 0; i < 3; ++i) sink->write(clip()[size_t(i)]);
    }
    EXPECT_EQ(readBytes(path("old.mp4")), "the previous output");
    EXPECT_EQ(listing(dir_), std::vector<std::string>{"old.mp4"});
}

TEST_F(VideoIoTest, FinishWithoutFramesIsAnErrorAndCreatesNothing) {
    VideoInfo info;
    info.width = 320;
    info.height = 240;
    auto sink = FrameSink::create(path("none.mp4"), info);
    EXPECT_NE(errorOf([&] { sink->finish(); }).find("no frames were written"), std::string::npos);
    EXPECT_TRUE(listing(dir_).empty());
    auto seq = FrameSink::create(path("s_%03d.png"), info);
    EXPECT_THROW(seq->finish(), Error);
    EXPECT_TRUE(listing(dir_).empty());
}

TEST_F(VideoIoTest, SinkRejectsAFrameOfAnotherSize) {
    auto sink = FrameSink::create(path("sizes.avi"), VideoInfo{});
    sink->write(clip()[0]);  // the first frame decides the size
    const std::string e = errorOf([&] { sink->write(cv::Mat(100, 100, CV_8UC3, cv::Scalar::all(0))); });
    EXPECT_NE(e.find("frame 1"), std::string::npos) << e;
    EXPECT_NE(e.find("expected 320x240"), std::string::npos) << e;
}

TEST_F(VideoIoTest, OutputPathsAreCheckedBeforeWork) {
    EXPECT_THROW(checkVideoOutputPath(path("out.xyz")), UsageError);
    EXPECT_THROW(checkVideoOutputPath(path("out")), UsageError);
    try {
        checkVideoOutputPath(path("no/such/folder/out.mp4"));
        FAIL() << "no error";
    } catch (const UsageError&) {
        FAIL() << "a missing folder is a runtime error, not a usage error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
    }
    EXPECT_NO_THROW(checkVideoOutputPath(path("fine.mkv")));
    EXPECT_NO_THROW(checkVideoOutputPath(path("f_%04d.png")));
    EXPECT_THROW(checkVideoOutputPath(path("f_%04d.xyz")), UsageError);
    EXPECT_TRUE(listing(dir_).empty());
}

TEST_F(VideoIoTest, SoundOfTheInputIsCarriedOver) {
    if (findProgram("ffmpeg").empty() || findProgram("ffprobe").empty())
        GTEST_SKIP() << "ffmpeg/ffprobe not installed (tests/install_deps.sh installs them)";
    const ProgramResult made = runProgram({"ffmpeg", "-nostdin", "-v", "error", "-y", "-f", "lavfi", "-i",
                                           "sine=frequency=440:duration=2", "-f", "lavfi", "-i",
                                           "testsrc=size=160x120:rate=10:duration=2", "-map", "1:v", "-map", "0:a",
                                           "-c:v", "mpeg4", "-c:a", "aac", "-shortest", path("with_sound.mp4")});
    ASSERT_EQ(made.exitCode, 0) << made.err;

    auto source = FrameSource::open(path("with_sound.mp4"));
    EXPECT_TRUE(source->info().hasAudio);
    auto sink = FrameSink::create(path("painted.mp4"), source->info(), path("with_sound.mp4"));
    cv::Mat f;
    while (source->read(f)) sink->write(cv::Scalar::all(255) - f);
    sink->finish();
    EXPECT_EQ(sink->warning(), "");
    EXPECT_EQ(probeHasAudio(path("painted.mp4")), std::optional<bool>(true));
    auto back = FrameSource::open(path("painted.mp4"));
    EXPECT_EQ(readAll(*back).size(), size_t(source->framesRead()));

    // Without audioFrom, or from a silent file, the output is silent and nothing is said.
    impasto::testing::writeClip(clip(), path("silent.mp4"), 25);
    auto quiet = FrameSink::create(path("quiet.mkv"), VideoInfo{}, path("silent.mp4"));
    quiet->write(clip()[0]);
    quiet->finish();
    EXPECT_EQ(quiet->warning(), "");
    EXPECT_EQ(probeHasAudio(path("quiet.mkv")), std::optional<bool>(false));
    // Only the outputs remain: no temporaries.
    for (const auto& name : listing(dir_)) EXPECT_NE(name[0], '.') << name;

    // Without the programs the video is still written, silent, with a warning the CLI prints.
    fs::create_directories(dir_ / "nobin");
    const std::string savedPath = std::getenv("PATH") ? std::getenv("PATH") : "";
    ::setenv("PATH", (dir_ / "nobin").c_str(), 1);
    auto noTools = FrameSink::create(path("no_tools.mp4"), VideoInfo{}, path("with_sound.mp4"));
    noTools->write(clip()[0]);
    noTools->finish();
    ::setenv("PATH", savedPath.c_str(), 1);
    EXPECT_NE(noTools->warning().find("without the sound of"), std::string::npos) << noTools->warning();
    EXPECT_TRUE(fs::exists(path("no_tools.mp4")));
    EXPECT_EQ(probeHasAudio(path("no_tools.mp4")), std::optional<bool>(false));
}
