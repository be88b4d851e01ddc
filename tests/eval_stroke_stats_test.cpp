// Stroke lifetimes from --dump-strokes folders: births, deaths and survival counted per (layer, id), and
// malformed CSV rejected with the file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "base/error.hpp"
#include "eval/stroke_stats.hpp"
#include "io/stroke_dump.hpp"

namespace fs = std::filesystem;
using namespace impasto;

namespace {

class StrokeStatsTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() / ("impasto-strokes-" + std::to_string(::getpid()) + "-" + info->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    void writeFrame(int index, const std::string& body) const {
        std::ofstream(strokeDumpPath(dir_.string(), index)) << "id,layer,x,y\n" << body;
    }

    std::string errorOf(const std::string& body) const {
        writeFrame(0, body);
        try {
            readStrokeDump(strokeDumpPath(dir_.string(), 0));
        } catch (const Error& e) {
            return e.what();
        }
        return "";
    }

    fs::path dir_;
};

}  // namespace

TEST_F(StrokeStatsTest, BirthsDeathsAndSurvivalPerFrame) {
    writeFrame(0, "1,0,10.5,20\n2,0,11,21\n3,1,5,5\n4,1,6,6\n");
    writeFrame(1, "1,0,10.7,20.1\n2,0,11,21\n3,1,5,5\n5,1,7,7\n");  // 4 died, 5 was born
    writeFrame(2, "1,0,11,20\n5,1,7,7\n6,0,1,1\n7,0,2,2\n8,0,3,3\n");  // 2 and 3 died; 6, 7, 8 born
    const StrokeStats s = readStrokeStats(dir_.string());
    ASSERT_EQ(s.frames.size(), 3u);
    EXPECT_EQ(s.frames[0].strokes, 4);
    EXPECT_EQ(s.frames[0].births, 4);
    EXPECT_EQ(s.frames[0].deaths, 0);
    EXPECT_EQ(s.frames[1].births, 1);
    EXPECT_EQ(s.frames[1].deaths, 1);
    EXPECT_DOUBLE_EQ(s.frames[1].survival, 0.75);
    EXPECT_EQ(s.frames[2].births, 3);
    EXPECT_EQ(s.frames[2].deaths, 2);
    EXPECT_DOUBLE_EQ(s.frames[2].survival, 0.5);
    EXPECT_DOUBLE_EQ(s.meanSurvival, 0.625);
    EXPECT_DOUBLE_EQ(s.minSurvival, 0.5);
    EXPECT_DOUBLE_EQ(s.meanBirths, 2.0);
    EXPECT_DOUBLE_EQ(s.meanDeaths, 1.5);
    EXPECT_DOUBLE_EQ(s.meanStrokes, 13.0 / 3.0);

    EXPECT_EQ(readStrokeStats(dir_.string(), 2).frames.size(), 2u);
}

TEST_F(StrokeStatsTest, TheSameIdOnAnotherLayerIsAnotherStroke) {
    writeFrame(0, "1,0,0,0\n1,1,0,0\n");
    writeFrame(1, "1,0,0,0\n");
    const StrokeStats s = readStrokeStats(dir_.string());
    EXPECT_EQ(s.frames[0].strokes, 2);
    EXPECT_EQ(s.frames[1].deaths, 1);
}

TEST_F(StrokeStatsTest, OneFrameHasNoLossesAndAnEmptyFrameIsAllowed) {
    writeFrame(0, "");
    writeFrame(1, "9,0,1,1\n");
    const StrokeStats s = readStrokeStats(dir_.string());
    EXPECT_EQ(s.frames[0].strokes, 0);
    EXPECT_DOUBLE_EQ(s.frames[1].survival, 1.0);
    EXPECT_DOUBLE_EQ(s.meanSurvival, 1.0);
}

TEST_F(StrokeStatsTest, ReadsWhatTheStrokeDumpWrites) {
    Stroke a;
    a.id = 42;
    a.layer = 2;
    a.controlPoints = {{3.25f, 4.5f}, {5.f, 6.f}};
    writeStrokeDump(dir_.string(), 0, {a});
    const auto anchors = readStrokeDump(strokeDumpPath(dir_.string(), 0));
    ASSERT_EQ(anchors.size(), 1u);
    EXPECT_EQ(anchors[0].id, 42u);
    EXPECT_EQ(anchors[0].layer, 2);
    EXPECT_DOUBLE_EQ(anchors[0].x, 3.25);
    EXPECT_DOUBLE_EQ(anchors[0].y, 4.5);
}

TEST_F(StrokeStatsTest, MalformedCsvNamesFileAndLine) {
    const std::string file = strokeDumpPath(dir_.string(), 0);
    std::string e = errorOf("1,0,1,1\n2,0,1\n");
    EXPECT_NE(e.find("cannot read '" + file + "': line 3: expected 4 fields"), std::string::npos) << e;
    e = errorOf("1,0,abc,1\n");
    EXPECT_NE(e.find("line 2: x 'abc' is not a number"), std::string::npos) << e;
    e = errorOf("-1,0,1,1\n");
    EXPECT_NE(e.find("line 2: id '-1'"), std::string::npos) << e;
    e = errorOf("1,0,1,1\n1,0,2,2\n");
    EXPECT_NE(e.find("line 3: stroke 1 of layer 0 appears twice"), std::string::npos) << e;
    e = errorOf("1,0,nan,1\n");
    EXPECT_NE(e.find("line 2"), std::string::npos) << e;

    std::ofstream(file) << "x,y\n1,2\n";
    try {
        readStrokeDump(file);
        FAIL();
    } catch (const Error& err) {
        EXPECT_NE(std::string(err.what()).find("line 1: expected the header id,layer,x,y"), std::string::npos);
    }
}

TEST_F(StrokeStatsTest, MissingFolderOrDumpIsAnError) {
    EXPECT_THROW(readStrokeStats((dir_ / "nope").string()), Error);
    try {
        readStrokeStats(dir_.string());
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("holds no strokes_00000.csv"), std::string::npos);
    }
}
