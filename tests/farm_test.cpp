// A film in chunks: the plan (boundaries at cuts, overlaps that never reach past the chunk before), the
// join (every frame accounted for, the overlap dissolved), `paint --range` (global frame numbers, the
// same frames as a run from the same start), and `impasto farm --scheduler local` run as a user would:
// seamless by the temporal warping error, a rerun repainting only what is missing, failures in one line.
// The farm on a real Slurm cluster is tests/farm_slurm_test.sh.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <vector>

#include <opencv2/core.hpp>

#include "base/error.hpp"
#include "eval/temporal_error.hpp"
#include "farm/chunk_join.hpp"
#include "farm/chunk_plan.hpp"
#include "io/frame_source.hpp"
#include "io/video_info.hpp"
#include "support/known_motion.hpp"
#include "support/run_cli.hpp"

namespace fs = std::filesystem;
using namespace impasto;
using namespace impasto::testing;

namespace {

const std::string kData = "/usr/share/doc/opencv-doc/examples/data/";

std::string frameFile(const fs::path& dir, const char* pattern, int i) {
    return formatSequencePath((dir / pattern).string(), i);
}

// The worst frame's temporal warping error over the median of the other frames', and the whole clip's.
struct Steadiness {
    double worstOverMedian = 0, error = 0;
    int worstFrame = 0;
};

Steadiness steadiness(const std::string& input, const std::string& painted) {
    const TemporalError t = temporalWarpingError(*FrameSource::open(input), *FrameSource::open(painted));
    Steadiness s;
    s.error = t.error;
    for (size_t i = 0; i < t.perFrame.size(); ++i) {
        std::vector<double> others = t.perFrame;
        others.erase(others.begin() + long(i));
        std::nth_element(others.begin(), others.begin() + long(others.size() / 2), others.end());
        const double ratio = t.perFrame[i] / others[others.size() / 2];
        if (ratio > s.worstOverMedian) {
            s.worstOverMedian = ratio;
            s.worstFrame = int(i) + 1;
        }
    }
    return s;
}

}  // namespace

TEST(FarmPlan, EvenChunksStartOverlapFramesEarly) {
    const std::vector<Chunk> plan = planChunks(48, 4, 8, {});
    ASSERT_EQ(plan.size(), 4u);
    EXPECT_EQ(plan[0], (Chunk{0, 12, 0}));
    EXPECT_EQ(plan[1], (Chunk{12, 24, 4}));
    EXPECT_EQ(plan[2], (Chunk{24, 36, 16}));
    EXPECT_EQ(plan[3], (Chunk{36, 48, 28}));
}

TEST(FarmPlan, BoundariesMoveToNearbyCutsAndNeedNoOverlapThere) {
    // Cuts at 14 and 38 are within a quarter chunk (3 frames) of 12 and 36; 30 is not near 24.
    const std::vector<Chunk> plan = planChunks(48, 4, 8, {14, 30, 38});
    ASSERT_EQ(plan.size(), 4u);
    EXPECT_EQ(plan[1], (Chunk{14, 24, 14}));
    EXPECT_EQ(plan[2], (Chunk{24, 38, 16}));
    EXPECT_EQ(plan[3], (Chunk{38, 48, 38}));
}

TEST(FarmPlan, AnOverlapNeverReachesBeforeTheChunkBefore) {
    const std::vector<Chunk> plan = planChunks(10, 5, 8, {});
    ASSERT_EQ(plan.size(), 5u);
    for (size_t k = 1; k < plan.size(); ++k) EXPECT_EQ(plan[k].first, plan[k - 1].begin) << k;
    EXPECT_EQ(planChunks(3, 8, 0, {}).size(), 3u);  // no more chunks than frames
    EXPECT_THROW(planChunks(10, 0, 0, {}), UsageError);
    EXPECT_THROW(planChunks(10, 2, -1, {}), UsageError);
}

TEST(FarmJoin, TheOverlapDissolvesIntoTheLaterChunk) {
    std::vector<ChunkFiles> chunks{{"b_%06d.png", 8, 16}, {"a_%06d.png", 0, 12}};
    const std::vector<JoinFrame> plan = planJoin(chunks, 24, Seam::Dissolve);
    ASSERT_EQ(plan.size(), 24u);
    EXPECT_EQ(chunks[0].pattern, "a_%06d.png");  // sorted by first frame
    for (int t = 0; t < 8; ++t) EXPECT_EQ(plan[size_t(t)].from, 0) << t;
    float last = 0.f;
    for (int t = 8; t < 12; ++t) {
        EXPECT_EQ(plan[size_t(t)].from, 0);
        EXPECT_EQ(plan[size_t(t)].to, 1);
        EXPECT_GT(plan[size_t(t)].toWeight, last) << t;
        EXPECT_LT(plan[size_t(t)].toWeight, 1.f) << t;
        last = plan[size_t(t)].toWeight;
    }
    for (int t = 12; t < 24; ++t) EXPECT_EQ(plan[size_t(t)].from, 1) << t;
    EXPECT_NEAR(plan[8].toWeight + plan[11].toWeight, 1.f, 1e-6f);  // symmetric about the overlap's middle

    const std::vector<JoinFrame> cut = planJoin(chunks, 24, Seam::Cut);
    for (int t = 0; t < 12; ++t) EXPECT_EQ(cut[size_t(t)].to, -1) << t;
    EXPECT_EQ(cut[11].from, 0);
    EXPECT_EQ(cut[12].from, 1);
}

TEST(FarmJoin, ADissolveIsAsLongAsItsSeamNeeds) {
    // A still input; the earlier painting flickers a little from frame to frame (noise), the later one
    // is the same painting (nothing to hide: the shortest dissolve) or its negative (the whole span).
    const cv::Mat photo = makeKnownMotionClip(kData + "fruits.jpg", {96, 72}, 1).frames[0];
    const int span = 8;
    SpanFrames same, negative;
    for (int t = 0; t <= span; ++t) {
        const cv::Mat earlier = addSensorNoise(photo, 2.0, uint64_t(t) + 1);
        for (SpanFrames* f : {&same, &negative}) {
            f->input.push_back(photo);
            f->earlier.push_back(earlier);
        }
        if (t == 0) continue;
        same.later.push_back(addSensorNoise(photo, 2.0, uint64_t(t) + 100));
        cv::Mat inverted;
        cv::bitwise_not(earlier, inverted);
        negative.later.push_back(inverted);
    }
    EXPECT_LE(balancedDissolveLength(same), 3);
    EXPECT_EQ(balancedDissolveLength(negative), span);

    std::vector<ChunkFiles> chunks{{"a_%06d.png", 0, 12}, {"b_%06d.png", 4, 12}};
    std::vector<JoinFrame> plan = planJoin(chunks, 16, Seam::Dissolve);
    const std::vector<DissolveSpan> spans = dissolveSpans(plan);
    ASSERT_EQ(spans.size(), 1u);
    EXPECT_EQ(spans[0].first, 4);
    EXPECT_EQ(spans[0].end, 12);
    shortenDissolve(plan, spans[0], 3);
    for (int t = 4; t < 9; ++t) EXPECT_EQ(plan[size_t(t)].to, -1) << t;  // the later chunk only settles
    for (int t = 9; t < 12; ++t) EXPECT_EQ(plan[size_t(t)].to, 1) << t;
    EXPECT_NEAR(plan[10].toWeight, 0.5f, 1e-6f);
    EXPECT_EQ(dissolveSpans(plan)[0].first, 9);
}

TEST(FarmJoin, EveryFrameMustBeInAChunk) {
    std::vector<ChunkFiles> gap{{"a_%06d.png", 0, 10}, {"b_%06d.png", 12, 8}};
    try {
        planJoin(gap, -1, Seam::Dissolve);
        FAIL() << "a gap was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("frames 10-11 of the film (20 frames) are in none of the chunks"),
                  std::string::npos)
            << e.what();
    }
    std::vector<ChunkFiles> shortOfTheFilm{{"a_%06d.png", 0, 20}};
    EXPECT_THROW(planJoin(shortOfTheFilm, 24, Seam::Dissolve), Error);
    std::vector<ChunkFiles> pastTheFilm{{"a_%06d.png", 0, 30}};
    EXPECT_THROW(planJoin(pastTheFilm, 24, Seam::Dissolve), Error);
    std::vector<ChunkFiles> three{{"a_%06d.png", 0, 12}, {"b_%06d.png", 4, 12}, {"c_%06d.png", 8, 12}};
    EXPECT_THROW(planJoin(three, -1, Seam::Dissolve), Error);
}

TEST(FarmCli, RangeKeepsTheFilmsFrameNumbersAndPaintsAsARunFromTheSameStart) {
    const fs::path dir = freshDir("farm_range");
    writeClip(makeKnownMotionClip(kData + "fruits.jpg", {160, 120}, 12).frames, (dir / "in_%05d.png").string(), 25);
    fs::create_directories(dir / "whole");
    fs::create_directories(dir / "chunk");
    const std::string in = quoted(dir / "in_%05d.png");
    ASSERT_EQ(runImpasto("paint " + in + " " + quoted(dir / "whole/f_%06d.png") + " -q").exitCode, 0);
    // Frames [8, 12) starting 6 early: files 2 ... 11, the same bytes as the whole run's (it starts at 0
    // only because frame 0 is where the whole run starts: here frame 2).
    const CliRun r = runImpasto("paint " + in + " " + quoted(dir / "chunk/f_%06d.png") + " --range 8:12 --overlap 6 -q");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_FALSE(fs::exists(frameFile(dir, "chunk/f_%06d.png", 1)));
    for (int t = 2; t < 12; ++t) ASSERT_TRUE(fs::exists(frameFile(dir, "chunk/f_%06d.png", t))) << t;
    EXPECT_FALSE(fs::exists(frameFile(dir, "chunk/f_%06d.png", 12)));
    fs::create_directories(dir / "from0");
    ASSERT_EQ(runImpasto("paint " + in + " " + quoted(dir / "from0/f_%06d.png") + " --range 0:4 -q").exitCode, 0);
    for (int t = 0; t < 4; ++t)
        EXPECT_EQ(readFile(frameFile(dir, "from0/f_%06d.png", t)), readFile(frameFile(dir, "whole/f_%06d.png", t))) << t;
    EXPECT_NE(readFile(frameFile(dir, "chunk/f_%06d.png", 8)), readFile(frameFile(dir, "whole/f_%06d.png", 8)));
}

TEST(FarmCli, BadRangesAndJoinsAreOneLine) {
    const fs::path dir = freshDir("farm_bad");
    writeClip(makeKnownMotionClip(kData + "fruits.jpg", {160, 120}, 6).frames, (dir / "in_%05d.png").string(), 25);
    const std::string in = quoted(dir / "in_%05d.png"), out = quoted(dir / "out_%05d.png");
    struct Case {
        std::string args, message;
        int exitCode;
    };
    const std::vector<Case> cases{
        {"paint " + in + " " + out + " --range 5:3", "invalid --range '5:3': expected A:B with 0 <= A < B", 2},
        {"paint " + in + " " + out + " --range x", "invalid --range 'x'", 2},
        {"paint " + in + " " + out + " --range 4:9", "--range 4:9 ends past the end of", 2},
        {"paint " + in + " " + out + " --range 6:", "--range 6: starts past the end of", 2},
        {"paint " + in + " " + out + " --overlap 2", "--overlap needs --range", 2},
        {"paint " + in + " " + out + " --range 0:2 --frames 2", "--frames and --range cannot be combined", 2},
        {"eval " + in + " " + in + " --range 2:1", "invalid --range '2:1'", 2},
        {"join " + quoted(dir / "j.mp4") + " " + quoted(dir / "in_00000.png"), "is not an image pattern", 2},
        {"join " + quoted(dir / "j.mp4") + " " + in + " --input " + in + " --frames 8",
         "frames 6-7 of the film (8 frames) are in none of the chunks", 1},
        {"join " + quoted(dir / "j.mp4") + " " + in + " --seam wipe", "unknown --seam 'wipe'", 2},
        {"farm " + in + " " + out + " --chunks 0 --scheduler local", "invalid --chunks 0", 2},
        {"farm " + in + " " + out + " --chunks 2 --scheduler pbs", "unknown --scheduler 'pbs'", 2},
        {"farm " + in + " " + quoted(dir / "still.png") + " --chunks 2 --scheduler local", "the farm paints films", 2},
    };
    for (const Case& c : cases) {
        const CliRun r = runImpasto(c.args);
        EXPECT_EQ(r.exitCode, c.exitCode) << c.args << "\n" << r.err;
        EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
        EXPECT_EQ(lineCount(r.err), 1) << c.args << "\n" << r.err;
    }
    EXPECT_FALSE(fs::exists(dir / "j.mp4"));
    // eval --range compares the frames of the range alone, and numbers them as the clip does.
    const CliRun e = runImpasto("eval " + in + " " + in + " --range 2:5");
    ASSERT_EQ(e.exitCode, 0) << e.err;
    EXPECT_NE(e.out.find("frames compared: 3"), std::string::npos) << e.out;
}

// The seam test: four chunks of a known walk joined by the farm are as steady as one process, frame by
// frame; four chunks without overlap are not (so the bar can fail).
TEST(FarmCli, LocalFarmJoinsChunksWithoutAVisibleSeam) {
    const fs::path dir = freshDir("farm_seams");
    const int frames = 48;
    writeClip(makeKnownMotionClip(kData + "fruits.jpg", {320, 240}, frames).frames, (dir / "in_%05d.png").string(), 25);
    for (const char* d : {"one", "farm", "hard"}) fs::create_directories(dir / d);
    const std::string in = quoted(dir / "in_%05d.png");
    ASSERT_EQ(runImpasto("paint " + in + " " + quoted(dir / "one/f_%05d.png") + " -q").exitCode, 0);
    const CliRun farm = runImpasto("farm " + in + " " + quoted(dir / "farm/f_%05d.png") +
                                   " --chunks 4 --scheduler local --work " + quoted(dir / "work"));
    ASSERT_EQ(farm.exitCode, 0) << farm.err;
    EXPECT_NE(farm.err.find("48 frames in 4 chunks"), std::string::npos) << farm.err;
    const CliRun hard = runImpasto("farm " + in + " " + quoted(dir / "hard/f_%05d.png") +
                                   " --chunks 4 --overlap 0 --scheduler local -q --work " + quoted(dir / "hard_work"));
    ASSERT_EQ(hard.exitCode, 0) << hard.err;
    for (int t = 0; t < frames; ++t) ASSERT_TRUE(fs::exists(frameFile(dir, "farm/f_%05d.png", t))) << t;
    EXPECT_FALSE(fs::exists(frameFile(dir, "farm/f_%05d.png", frames)));

    const std::string input = (dir / "in_%05d.png").string();
    const Steadiness one = steadiness(input, (dir / "one/f_%05d.png").string());
    const Steadiness joined = steadiness(input, (dir / "farm/f_%05d.png").string());
    const Steadiness seams = steadiness(input, (dir / "hard/f_%05d.png").string());
    EXPECT_LE(joined.worstOverMedian, 1.5) << "frame " << joined.worstFrame;
    EXPECT_LE(joined.error, 1.1 * one.error) << joined.error << " vs one process " << one.error;
    EXPECT_GT(seams.worstOverMedian, 3.0) << "hard seams should show, at frame " << seams.worstFrame;
    std::printf("one process: worst frame %.2fx the median, E %.6f; farm: worst %.2fx (frame %d), E %.6f "
                "(%.3fx); no overlap: worst %.2fx (frame %d)\n",
                one.worstOverMedian, one.error, joined.worstOverMedian, joined.worstFrame, joined.error,
                joined.error / one.error, seams.worstOverMedian, seams.worstFrame);
}

TEST(FarmCli, ARerunPaintsOnlyWhatIsMissingAndAFailedChunkIsNamed) {
    const fs::path dir = freshDir("farm_rerun");
    writeClip(makeKnownMotionClip(kData + "fruits.jpg", {160, 120}, 16).frames, (dir / "in_%05d.png").string(), 25);
    const std::string in = quoted(dir / "in_%05d.png"), out = quoted(dir / "film.mp4");
    const std::string farm = "farm " + in + " " + out + " --chunks 4 --overlap 2 --scheduler local";
    ASSERT_EQ(runImpasto(farm).exitCode, 0);
    const std::string first = readFile(dir / "film.mp4");
    const fs::path work = dir / "film.mp4.farm";
    ASSERT_TRUE(fs::is_directory(work / "chunk_002"));
    fs::remove_all(work / "chunk_002");
    fs::remove(formatSequencePath((work / "chunk_001/f_%06d.png").string(), 5));
    const CliRun again = runImpasto(farm);
    ASSERT_EQ(again.exitCode, 0) << again.err;
    EXPECT_NE(again.err.find("chunk_001 lacks frame 5: painting it again"), std::string::npos) << again.err;
    EXPECT_NE(again.err.find("2 of the chunks are painted already"), std::string::npos) << again.err;
    EXPECT_EQ(readFile(dir / "film.mp4"), first);  // the same plan paints the same bytes
    EXPECT_EQ(readFile(work / "logs/paint_local_0.log").find("painted already"), std::string::npos);

    // Another look in the same work folder is refused rather than mixed with the chunks there.
    const CliRun other = runImpasto(farm + " --seed 9");
    EXPECT_EQ(other.exitCode, 2);
    EXPECT_NE(other.err.find("holds the plan of another farm run"), std::string::npos) << other.err;

    // A frame that can no longer be read fails its chunk: the farm names it, and the film stays as it was.
    const std::string frame13 = formatSequencePath((dir / "in_%05d.png").string(), 13), saved = readFile(frame13);
    std::ofstream(frame13, std::ios::trunc) << "not a png";
    fs::remove_all(work / "chunk_003");
    const CliRun broken = runImpasto(farm);
    EXPECT_EQ(broken.exitCode, 1);
    EXPECT_NE(broken.err.find("impasto: chunks failed: chunk 3 (see "), std::string::npos) << broken.err;
    EXPECT_EQ(lineCount(broken.err.substr(broken.err.find("impasto: chunks failed"))), 1) << broken.err;
    EXPECT_EQ(readFile(dir / "film.mp4"), first);
    EXPECT_TRUE(fs::is_directory(work / "chunk_000"));  // kept for the rerun
    std::ofstream(frame13, std::ios::trunc | std::ios::binary) << saved;
    ASSERT_EQ(runImpasto(farm).exitCode, 0);
    EXPECT_EQ(readFile(dir / "film.mp4"), first);

    // A film that cannot be read is said before any chunk is planned.
    std::ofstream(frame13, std::ios::trunc) << "not a png";
    const CliRun unreadable = runImpasto("farm " + in + " " + quoted(dir / "other.mp4") + " --chunks 2 --scheduler local");
    EXPECT_EQ(unreadable.exitCode, 1);
    EXPECT_NE(unreadable.err.find("in_00013.png"), std::string::npos) << unreadable.err;
    EXPECT_FALSE(fs::exists(dir / "other.mp4.farm/chunk_000"));
}
