// The pieces `impasto bench` is built from: the peer filters it races against (OpenCV oilPainting and
// stylization, G'MIC fx_brushify) and the stacked-bar SVG chart it writes. No device needed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "base/error.hpp"
#include "bench/chart_svg.hpp"
#include "bench/peers.hpp"
#include "io/image_io.hpp"
#include "io/subprocess.hpp"

namespace fs = std::filesystem;
using namespace impasto;

namespace {

const char* kFruits = "/usr/share/doc/opencv-doc/examples/data/fruits.jpg";

// Two frames of a tiny "clip": the photo, then the photo moved 3 px right.
std::vector<cv::Mat> fruitFrames(cv::Size size) {
    cv::Mat first;
    cv::resize(readImageRgb8(kFruits), first, size, 0, 0, cv::INTER_AREA);
    cv::Mat second;
    const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 3, 0, 1, 0);
    cv::warpAffine(first, second, shift, size, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    return {first, second};
}

void expectPaintedFrames(const PeerResult& peer, const std::vector<cv::Mat>& input) {
    ASSERT_TRUE(peer.skipped.empty()) << peer.skipped;
    ASSERT_EQ(peer.frames.size(), input.size());
    ASSERT_EQ(peer.msPerFrame.size(), input.size());
    for (size_t i = 0; i < input.size(); ++i) {
        EXPECT_EQ(peer.frames[i].size(), input[i].size()) << peer.name << " frame " << i;
        EXPECT_EQ(peer.frames[i].type(), CV_8UC3) << peer.name << " frame " << i;
        EXPECT_GT(cv::norm(peer.frames[i], input[i], cv::NORM_L1), 0.0)
            << peer.name << " left frame " << i << " as it was";
        EXPECT_GT(peer.msPerFrame[i], 0.0) << peer.name << " frame " << i;
    }
}

size_t countOf(const std::string& haystack, const std::string& needle) {
    size_t n = 0;
    for (size_t at = haystack.find(needle); at != std::string::npos; at = haystack.find(needle, at + 1)) ++n;
    return n;
}

}  // namespace

TEST(BenchPeers, OilPaintingPaintsEveryFrameAtItsSize) {
    const auto frames = fruitFrames({160, 120});
    expectPaintedFrames(runOilPainting(frames), frames);
}

TEST(BenchPeers, StylizationPaintsEveryFrameAtItsSize) {
    const auto frames = fruitFrames({160, 120});
    expectPaintedFrames(runStylization(frames), frames);
}

TEST(BenchPeers, OpenCvPeersRejectFramesThatAreNotRgb8) {
    const std::vector<cv::Mat> grey = {cv::Mat(8, 8, CV_8UC1, cv::Scalar(0))};
    EXPECT_THROW(runOilPainting(grey), Error);
    EXPECT_THROW(runStylization({cv::Mat()}), Error);
}

TEST(BenchPeers, GmicBrushifyPaintsAFrameAtItsSize) {
    if (findProgram("gmic").empty()) GTEST_SKIP() << "gmic not installed (apt-get install gmic)";
    const auto frames = fruitFrames({96, 72});
    const std::vector<cv::Mat> one = {frames[0]};
    const fs::path dir = fs::temp_directory_path() / ("impasto-bench-gmic-" + std::to_string(::getpid()));
    const PeerResult peer = runGmicBrushify(one, dir.string());
    expectPaintedFrames(peer, one);
    EXPECT_TRUE(fs::is_empty(dir)) << "the PNGs passed to gmic are left behind";
    fs::remove_all(dir);

    // gmic would expand "$HOME" in the file name and look for another file: refused up front.
    const PeerResult dollar = runGmicBrushify(one, (dir / "$HOME").string());
    EXPECT_NE(dollar.skipped.find("character gmic rewrites"), std::string::npos) << dollar.skipped;
    EXPECT_FALSE(fs::exists(dir / "$HOME"));
}

TEST(BenchPeers, GmicIsSkippedWithAReasonWhenMissing) {
    const char* oldPath = std::getenv("PATH");
    const std::string saved = oldPath ? oldPath : "";
    ::setenv("PATH", "/nonexistent", 1);
    const PeerResult peer = runGmicBrushify(fruitFrames({32, 24}), fs::temp_directory_path().string());
    ::setenv("PATH", saved.c_str(), 1);
    EXPECT_EQ(peer.skipped, "gmic not installed (apt-get install gmic)");
    EXPECT_TRUE(peer.frames.empty());
}

TEST(BenchChart, DrawsEverySegmentLegendAndTotal) {
    const std::vector<ChartBar> bars = {
        {"impasto curly", {{"tensor", 12.5}, {"tracing", 30}, {"draw", 57.5}}},
        {"oilPainting", {{"filter", 57}}},
        {"impasto impressionist", {{"draw", 40}, {"tensor", 8}}},
    };
    const std::string svg = stackedBarSvg("640x360, per frame", "ms", bars);
    EXPECT_EQ(svg.rfind("<svg ", 0), 0u) << "not an SVG document at the start";
    EXPECT_NE(svg.find("xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    EXPECT_EQ(countOf(svg, "<rect class=\"seg\""), 6u);    // one per stage segment
    EXPECT_EQ(countOf(svg, "<rect class=\"key\""), 4u);    // one legend swatch per distinct stage
    for (const char* stage : {"tensor", "tracing", "draw", "filter"})
        EXPECT_EQ(countOf(svg, std::string(">") + stage + "</text>"), 1u) << stage << " not once in the legend";
    for (const char* total : {">100 ms</text>", ">57.0 ms</text>", ">48.0 ms</text>"})
        EXPECT_NE(svg.find(total), std::string::npos) << total;
    EXPECT_NE(svg.find("<text class=\"unit\""), std::string::npos);
    EXPECT_NE(svg.find("<text class=\"tick\""), std::string::npos);
    // The same stage keeps its colour: "draw" is the 3rd stage met, "tensor" the 1st.
    EXPECT_EQ(countOf(svg, "fill=\"#edc948\""), 0u);
    EXPECT_EQ(countOf(svg, "fill=\"#4e79a7\""), 3u);  // tensor: two segments and its swatch
    EXPECT_EQ(countOf(svg, "fill=\"#e15759\""), 3u);  // draw: two segments and its swatch
    // Every tag that opens is closed or self-closing, roughly: as many '<' as '>'.
    EXPECT_EQ(countOf(svg, "<"), countOf(svg, ">"));
}

TEST(BenchChart, EscapesText) {
    const std::string svg = stackedBarSvg("a & b", "ms \"wall\"", {{"R&D <fast>", {{"x<y", 1.0}}}});
    EXPECT_NE(svg.find("R&amp;D &lt;fast&gt;"), std::string::npos);
    EXPECT_NE(svg.find("x&lt;y"), std::string::npos);
    EXPECT_NE(svg.find("a &amp; b"), std::string::npos);
    EXPECT_NE(svg.find("ms &quot;wall&quot;"), std::string::npos);
    EXPECT_EQ(svg.find("R&D"), std::string::npos);
    EXPECT_EQ(svg.find("<fast>"), std::string::npos);
}

TEST(BenchChart, RejectsNothingToDrawAndBadValues) {
    EXPECT_THROW(stackedBarSvg("empty", "ms", {}), Error);
    EXPECT_THROW(stackedBarSvg("negative", "ms", {{"a", {{"s", -1.0}}}}), Error);
    EXPECT_THROW(stackedBarSvg("nan", "ms", {{"a", {{"s", std::nan("")}}}}), Error);
}

TEST(BenchChart, AllZeroBarsStillDrawAnAxis) {
    const std::string svg = stackedBarSvg("idle", "ms", {{"a", {{"s", 0.0}}}, {"b", {}}});
    EXPECT_EQ(countOf(svg, "<rect class=\"seg\""), 1u);
    EXPECT_NE(svg.find(">0 ms</text>"), std::string::npos);
    EXPECT_NE(svg.find("<text class=\"tick\""), std::string::npos);
}
