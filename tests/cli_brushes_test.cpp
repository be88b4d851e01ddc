// The artist's brushes (--brush-dir), the strokes as SVG (--svg, --svg-dir) and the time-lapse
// (--timelapse), run as a user would: what they put on the canvas, in the files, and the errors.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <gtest/gtest.h>

#include "io/image_io.hpp"
#include "io/stroke_svg.hpp"
#include "strokes/bspline.hpp"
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
const fs::path kShipped = fs::path(IMPASTO_SOURCE_DIR) / "bench" / "brushes";

double meanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat d;
    cv::absdiff(a, b, d);
    const cv::Scalar m = cv::mean(d);
    return (m[0] + m[1] + m[2]) / 3.0;
}

void writeGrey(const fs::path& path, const cv::Mat& grey) { ASSERT_TRUE(cv::imwrite(path.string(), grey)); }

void expectOneLineError(const testing::CliRun& r, const std::string& mention) {
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(mention), std::string::npos) << "expected '" << mention << "' in: " << r.err;
}

TEST(CliBrushes, ShippedBrushesChangeThePaintingVisibly) {
    const fs::path dir = freshDir("brushes_shipped");
    const std::string common = " --size 240x180 --seed 2 --quiet";
    auto plain = runImpasto("paint " + kFruits + " " + q(dir / "plain.png") + common);
    ASSERT_EQ(plain.exitCode, 0) << plain.err;
    auto brushed = runImpasto("paint " + kFruits + " " + q(dir / "brushed.png") + common + " --brush-dir " + q(kShipped));
    ASSERT_EQ(brushed.exitCode, 0) << brushed.err;
    const cv::Mat a = readImageRgb8((dir / "plain.png").string()), b = readImageRgb8((dir / "brushed.png").string());
    EXPECT_GT(meanAbsDiff(a, b), 4.0) << "the artist's brushes leave their own marks";
    // Each layer may take its own: a config naming one brush for all layers paints unlike all of them.
    std::ofstream(dir / "knife.json") << R"({"curly": {"layers": [{"brushes": "knife"}, {"brushes": "knife"}, {"brushes": "knife"}]}})";
    auto knife = runImpasto("paint " + kFruits + " " + q(dir / "knife.png") + common + " --brush-dir " + q(kShipped) +
                            " --config " + q(dir / "knife.json"));
    ASSERT_EQ(knife.exitCode, 0) << knife.err;
    EXPECT_GT(meanAbsDiff(readImageRgb8((dir / "knife.png").string()), b), 2.0);
}

// The strongest period of an image's luminance (mean removed), from the peak of its power spectrum over
// rings of equal frequency: where the strokes run does not matter.
double dominantPeriodPx(const cv::Mat& rgb, double minPeriod, double maxPeriod) {
    cv::Mat grey, f;
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
    grey.convertTo(f, CV_32F);
    f -= cv::mean(f)[0];
    cv::Mat spectrum;
    cv::dft(f, spectrum, cv::DFT_COMPLEX_OUTPUT);
    const int w = f.cols, h = f.rows;
    std::vector<double> ring(size_t(w), 0.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const double fx = (x <= w / 2 ? x : x - w) / double(w), fy = (y <= h / 2 ? y : y - h) / double(h);
            const double r = std::sqrt(fx * fx + fy * fy);
            if (r <= 0 || 1.0 / r < minPeriod || 1.0 / r > maxPeriod) continue;
            const cv::Vec2f c = spectrum.at<cv::Vec2f>(y, x);
            ring[size_t(std::lround(r * w))] += double(c[0]) * c[0] + double(c[1]) * c[1];
        }
    size_t best = 1;
    for (size_t i = 1; i < ring.size(); ++i)
        if (ring[i] > ring[best]) best = i;
    return double(w) / double(best);
}

// A brush whose relief is ridges along the stroke, 8 texels apart across its 64: painted 48 px wide,
// its strokes' luminance repeats every 6 px, from the relief's light alone (the input is one colour).
TEST(CliBrushes, RidgeBrushPutsTheRidgesPeriodOnTheCanvas) {
    const fs::path dir = freshDir("brushes_ridge");
    fs::create_directories(dir / "brushes");
    cv::Mat alpha(64, 256, CV_8U, cv::Scalar(255)), height(64, 256, CV_8U);
    for (int y = 0; y < 64; ++y)
        height.row(y).setTo(cv::Scalar(std::lround(128 + 110 * std::sin(2 * M_PI * (y + 0.5) / 8.0))));
    writeGrey(dir / "brushes" / "ridge_alpha.png", alpha);
    writeGrey(dir / "brushes" / "ridge_height.png", height);
    writeGrey(dir / "flat.png", cv::Mat(240, 320, CV_8U, cv::Scalar(150)));
    std::ofstream(dir / "one_layer.json")
        << R"({"curly": {"layers": [{"name": "broad", "cellPx": 24, "widthPx": 48, "stepPx": 8, "minDetail": "textureless",
               "brushes": "ridge"}]}})";
    auto r = runImpasto("paint " + q(dir / "flat.png") + " " + q(dir / "ridged.png") + " --quiet --brush-dir " +
                        q(dir / "brushes") + " --config " + q(dir / "one_layer.json"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const cv::Mat ridged = readImageRgb8((dir / "ridged.png").string());
    EXPECT_NEAR(dominantPeriodPx(ridged, 3.0, 20.0), 6.0, 0.75);
    // The same strokes with a smooth brush have no such period.
    cv::Mat smooth(64, 256, CV_8U, cv::Scalar(128));
    writeGrey(dir / "brushes" / "ridge_height.png", smooth);
    r = runImpasto("paint " + q(dir / "flat.png") + " " + q(dir / "smooth.png") + " --quiet --brush-dir " +
                   q(dir / "brushes") + " --config " + q(dir / "one_layer.json"));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    cv::Mat grey;
    cv::cvtColor(readImageRgb8((dir / "smooth.png").string()), grey, cv::COLOR_RGB2GRAY);
    cv::Scalar mean, sd;
    cv::meanStdDev(grey, mean, sd);
    cv::cvtColor(ridged, grey, cv::COLOR_RGB2GRAY);
    cv::Scalar mean2, sd2;
    cv::meanStdDev(grey, mean2, sd2);
    EXPECT_GT(sd2[0], 3.0 * std::max(sd[0], 0.5)) << "the ridges' light is the brush's doing";
}

// An RGBA texture's colour multiplies the stroke colour, in both styles: a red brush on a grey photo
// paints it red.
TEST(CliBrushes, ColourTextureMultipliesTheStrokeColour) {
    const fs::path dir = freshDir("brushes_colour");
    fs::create_directories(dir / "brushes");
    cv::Mat rgba(32, 128, CV_8UC4, cv::Scalar(0, 0, 255, 255));  // BGRA for imwrite: opaque red
    ASSERT_TRUE(cv::imwrite((dir / "brushes" / "red.png").string(), rgba));
    writeGrey(dir / "grey.png", cv::Mat(120, 160, CV_8U, cv::Scalar(180)));
    for (const std::string style : {"curly", "impressionist"}) {
        const fs::path out = dir / (style + ".png");
        auto r = runImpasto("paint " + q(dir / "grey.png") + " " + q(out) + " --quiet --style " + style + " --brush-dir " +
                            q(dir / "brushes"));
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const cv::Scalar mean = cv::mean(readImageRgb8(out.string()));
        EXPECT_GT(mean[0], 120) << style;
        EXPECT_LT(mean[1], 40) << style << ": green is multiplied by the brush's 0";
        EXPECT_LT(mean[2], 40) << style;
    }
}

TEST(CliBrushes, BadBrushFoldersGiveOneClearLine) {
    const fs::path dir = freshDir("brushes_bad");
    const std::string out = q(dir / "out.png");
    const auto paint = [&](const fs::path& brushes, const std::string& extra = "") {
        return runImpasto("paint " + kFruits + " " + out + " --size 64x48 --brush-dir " + q(brushes) + extra);
    };
    expectOneLineError(paint(dir / "nowhere"), "no such folder");
    fs::create_directories(dir / "empty");
    expectOneLineError(paint(dir / "empty"), "no brushes in");

    fs::create_directories(dir / "half");
    writeGrey(dir / "half" / "flat_alpha.png", cv::Mat(16, 64, CV_8U, cv::Scalar(255)));
    expectOneLineError(paint(dir / "half"), "flat_height.png");

    fs::create_directories(dir / "channels");
    writeGrey(dir / "channels" / "dab.png", cv::Mat(16, 64, CV_8UC3, cv::Scalar(200, 100, 50)));
    expectOneLineError(paint(dir / "channels"), "must be RGBA (4 channels)");

    fs::create_directories(dir / "rgbpair");
    writeGrey(dir / "rgbpair" / "x_alpha.png", cv::Mat(16, 64, CV_8UC3, cv::Scalar(255, 255, 255)));
    writeGrey(dir / "rgbpair" / "x_height.png", cv::Mat(16, 64, CV_8U, cv::Scalar(128)));
    expectOneLineError(paint(dir / "rgbpair"), "must be grey (1 channel)");

    fs::create_directories(dir / "broken");
    std::ofstream(dir / "broken" / "dab.png") << "not a picture";
    expectOneLineError(paint(dir / "broken"), "not a PNG file");

    std::ofstream(dir / "typo.json") << R"({"curly": {"layers": [{"brushes": "flta"}]}})";
    expectOneLineError(paint(kShipped, " --config " + q(dir / "typo.json")), "'flta'");
    EXPECT_FALSE(fs::exists(dir / "out.png"));
}

cv::Mat renderSvg(const fs::path& svg, const fs::path& png) {
    const std::string command = "rsvg-convert -o " + q(png) + " " + q(svg);
    EXPECT_EQ(std::system(command.c_str()), 0) << command;
    return readImageRgb8(png.string());
}

double correlation(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat ga, gb;
    cv::cvtColor(a, ga, cv::COLOR_RGB2GRAY);
    cv::cvtColor(b, gb, cv::COLOR_RGB2GRAY);
    cv::resize(ga, ga, {a.cols / 4, a.rows / 4}, 0, 0, cv::INTER_AREA);
    cv::resize(gb, gb, {b.cols / 4, b.rows / 4}, 0, 0, cv::INTER_AREA);
    ga.convertTo(ga, CV_64F);
    gb.convertTo(gb, CV_64F);
    ga -= cv::mean(ga)[0];
    gb -= cv::mean(gb)[0];
    return ga.dot(gb) / std::sqrt(ga.dot(ga) * gb.dot(gb));
}

int count(const std::string& text, const std::string& what) {
    int n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
}

// The Béziers are the B-spline itself, not a fit: every point of every segment agrees.
TEST(CliSvg, BezierSegmentsAreTheBSplineExactly) {
    const std::vector<glm::vec2> controls{{10, 10}, {30, 14}, {52, 40}, {60, 75}, {41, 90}};
    const std::vector<glm::vec2> padded = paddedControlPoints(controls);
    const std::vector<glm::vec2> b = bezierSegments(controls);
    ASSERT_EQ(b.size(), 4u * size_t(segmentCount(controls.size())));
    for (size_t seg = 0; seg * 4 < b.size(); ++seg)
        for (float t : {0.f, 0.2f, 0.5f, 0.8f, 1.f}) {
            const float s = 1.f - t;
            const glm::vec2 bezier = s * s * s * b[4 * seg] + 3.f * s * s * t * b[4 * seg + 1] +
                                     3.f * s * t * t * b[4 * seg + 2] + t * t * t * b[4 * seg + 3];
            const glm::vec2 spline = evaluateSegment(padded, int(seg), t);
            EXPECT_NEAR(bezier.x, spline.x, 1e-4f) << "segment " << seg << " t " << t;
            EXPECT_NEAR(bezier.y, spline.y, 1e-4f) << "segment " << seg << " t " << t;
        }
    EXPECT_EQ(b.front(), controls.front()) << "triple end knots: the curve starts at C0";
    EXPECT_NEAR(b.back().x, controls.back().x, 1e-5f);
}

TEST(CliSvg, EveryStrokeIsAPathAndTheSvgLooksLikeThePainting) {
    const fs::path dir = freshDir("svg_still");
    for (const std::string style : {"curly", "impressionist"}) {
        const fs::path svg = dir / (style + ".svg"), png = dir / (style + ".png");
        auto r = runImpasto("paint " + kFruits + " " + q(png) + " --size 320x240 --quiet --style " + style + " --svg " +
                            q(svg) + " --dump-strokes " + q(dir / style));
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const std::string text = readFile(svg);
        const int paths = count(text, "<path ");
        EXPECT_GE(paths, 500) << style;
        EXPECT_EQ(paths, lineCount(readFile(dir / style / "strokes_00000.csv")) - 1) << style << ": one path per stroke";
        EXPECT_GE(count(text, "<g id=\"layer"), 1);
        if (style == "curly") {
            EXPECT_EQ(count(text, "<g id=\"layer"), 3) << "a group per layer";
        }
        const double c = correlation(renderSvg(svg, dir / (style + "_svg.png")), readImageRgb8(png.string()));
        EXPECT_GE(c, 0.9) << style;
        std::printf("%s: %d paths, correlation with the painting %.3f\n", style.c_str(), paths, c);
    }
    // A clip writes one file per frame; --svg is for a still.
    auto r = runImpasto("paint " + kFruits + " " + q(dir / "x.mp4") + " --svg " + q(dir / "x.svg"));
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("--svg-dir"), std::string::npos) << r.err;
}

TEST(CliTimelapse, FilmsThePaintingBeingMadeAndEndsOnIt) {
    const fs::path dir = freshDir("timelapse");
    auto r = runImpasto("paint " + kFruits + " " + q(dir / "still.png") + " --size 320x240 --quiet --timelapse " +
                        q(dir / "making.mp4") + " --timelapse-seconds 1");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const cv::Mat painting = readImageRgb8((dir / "still.png").string());
    cv::VideoCapture video((dir / "making.mp4").string());
    ASSERT_TRUE(video.isOpened());
    std::vector<cv::Mat> frames;
    for (cv::Mat bgr; video.read(bgr);) {
        cv::Mat rgb;
        cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
        frames.push_back(rgb);
    }
    ASSERT_GE(frames.size(), 24u);
    EXPECT_EQ(frames.size(), 60u) << "1 s of painting and 1 s of the painting held, at 30 fps";
    const cv::Mat white(painting.size(), CV_8UC3, cv::Scalar(255, 255, 255));
    // The first frame is mostly canvas, the middle one part painted, the last the painting.
    EXPECT_LT(meanAbsDiff(frames.front(), white), meanAbsDiff(frames[15], white));
    EXPECT_GT(meanAbsDiff(frames.front(), painting), 3 * meanAbsDiff(frames[29], painting));
    // At the resolution H.264's 4:2:0 keeps colour at: the subsampling alone costs a painting's fine
    // coloured strokes ~1.7 at full resolution, whatever the encoder's quality.
    const auto chroma = [](const cv::Mat& m) {
        cv::Mat half;
        cv::resize(m, half, {m.cols / 2, m.rows / 2}, 0, 0, cv::INTER_AREA);
        return half;
    };
    EXPECT_LE(meanAbsDiff(chroma(frames.back()), chroma(painting)), 3.0);
    std::printf("timelapse: %zu frames, last frame's mean difference from the painting %.2f (%.2f at full size)\n",
                frames.size(), meanAbsDiff(chroma(frames.back()), chroma(painting)), meanAbsDiff(frames.back(), painting));
    r = runImpasto("paint " + kFruits + " " + q(dir / "x.png") + " --timelapse " + q(dir / "making.png"));
    EXPECT_EQ(r.exitCode, 2) << r.err;
}

TEST(CliTimelapse, FilmsAWideStillAtEightBits) {
    const fs::path dir = freshDir("timelapse_wide");
    // A 16-bit PNG painted to a 16-bit PNG: the half-float canvas, its time-lapse an 8-bit video.
    cv::Mat bgr, deep;
    cv::cvtColor(testing::loadPhoto("fruits.jpg", {160, 120}), bgr, cv::COLOR_RGB2BGR);
    bgr.convertTo(deep, CV_16U, 257.0);
    ASSERT_TRUE(cv::imwrite((dir / "deep.png").string(), deep));
    auto r = runImpasto("paint " + q(dir / "deep.png") + " " + q(dir / "still.png") + " --quiet --timelapse " +
                        q(dir / "making.mp4") + " --timelapse-seconds 0.5");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(cv::imread((dir / "still.png").string(), cv::IMREAD_UNCHANGED).depth(), CV_16U);
    const cv::Mat painting = readImageRgb8((dir / "still.png").string());
    cv::VideoCapture video((dir / "making.mp4").string());
    ASSERT_TRUE(video.isOpened());
    std::vector<cv::Mat> frames;
    for (cv::Mat frame; video.read(frame);) {
        cv::Mat rgb;
        cv::cvtColor(frame, rgb, cv::COLOR_BGR2RGB);
        frames.push_back(rgb);
    }
    ASSERT_EQ(frames.size(), 45u) << "0.5 s of painting and 1 s held, at 30 fps";
    const cv::Mat white(painting.size(), CV_8UC3, cv::Scalar(255, 255, 255));
    EXPECT_LT(meanAbsDiff(frames.front(), white), meanAbsDiff(frames[10], white));
    EXPECT_LE(meanAbsDiff(frames[14], painting), 6.0) << "the last painted frame is not the painting";
    EXPECT_LE(meanAbsDiff(frames.back(), painting), 6.0);
    std::printf("wide timelapse: %zu frames, last painted frame's mean difference from the painting %.2f\n",
                frames.size(), meanAbsDiff(frames[14], painting));
}

}  // namespace
}  // namespace impasto
