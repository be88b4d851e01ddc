// Colour depth through `impasto paint`: a still of more than 8 bits (16-bit PNG, float EXR) keeps its
// precision and its highlights through the stroke colours, the canvas and the file written; an 8-bit
// still stays 8-bit. The inputs are made here with OpenImageIO; the outputs are read back with it, as
// a user's other tools would read them.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>

#include "support/gpu_test.hpp"
#include "support/run_cli.hpp"

namespace impasto {
namespace {

namespace fs = std::filesystem;
using testing::freshDir;
using testing::runImpasto;

std::string q(const fs::path& p) { return testing::quoted(p); }

// An image file as OpenImageIO reads it: its sample type and its pixels as floats (0..1 for integers).
struct ReadBack {
    OIIO::TypeDesc type;
    int channels = 0;
    cv::Mat pixels;  // CV_32FC(channels)
};

ReadBack readBack(const fs::path& p) {
    ReadBack r;
    auto in = OIIO::ImageInput::open(p.string());
    if (!in) {
        ADD_FAILURE() << "cannot open " << p << ": " << OIIO::geterror();
        return r;
    }
    const OIIO::ImageSpec& spec = in->spec();
    r.type = spec.format;
    r.channels = spec.nchannels;
    r.pixels = cv::Mat(spec.height, spec.width, CV_32FC(spec.nchannels));
    EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, r.pixels.data)) << in->geterror();
    in->close();
    return r;
}

void write(const fs::path& p, const cv::Mat& pixels, OIIO::TypeDesc type) {
    auto out = OIIO::ImageOutput::create(p.string());
    ASSERT_TRUE(out) << OIIO::geterror();
    OIIO::ImageSpec spec(pixels.cols, pixels.rows, pixels.channels(), type);
    ASSERT_TRUE(out->open(p.string(), spec)) << out->geterror();
    cv::Mat f;
    pixels.convertTo(f, CV_32F);
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, f.data)) << out->geterror();
    ASSERT_TRUE(out->close());
}

// A smooth gradient in every channel, with some shapes for the strokes to follow: as floats in 0..1.
cv::Mat gradient(int w, int h) {
    cv::Mat m(h, w, CV_32FC3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            m.at<cv::Vec3f>(y, x) = cv::Vec3f((float(x) * float(h) + float(y)) / float(w * h), float(y) / float(h - 1),
                                              0.5f + 0.4f * float((x / 40 + y / 30) % 2) - 0.2f * float(x) / float(w));
    return m;
}

size_t distinctLevels(const cv::Mat& pixels, int channel, float scale) {
    std::set<int> levels;
    for (int y = 0; y < pixels.rows; ++y)
        for (int x = 0; x < pixels.cols; ++x)
            levels.insert(int(std::lround(pixels.ptr<float>(y)[x * pixels.channels() + channel] * scale)));
    return levels.size();
}

void expectPainted(const testing::CliRun& r) {
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err.find("validation"), std::string::npos) << r.err;
}

TEST(CliDepth, SixteenBitGradientGivesSixteenBitPngWithThousandsOfLevels) {
    const fs::path dir = freshDir("depth16");
    write(dir / "in.png", gradient(200, 150), OIIO::TypeDesc::UINT16);
    for (const char* style : {"curly", "impressionist"}) {
        const fs::path out = dir / (std::string(style) + ".png");
        expectPainted(runImpasto("paint " + q(dir / "in.png") + " " + q(out) + " --quiet --style " + style));
        const ReadBack painted = readBack(out);
        EXPECT_EQ(painted.type, OIIO::TypeDesc::UINT16) << style;
        const size_t levels = distinctLevels(painted.pixels, 0, 65535.f);
        EXPECT_GT(levels, 1000u) << style;
        // Painted at 8 bits, the same image has at most 256.
        EXPECT_GT(levels, 4 * 256u) << style;
    }
    // A sequence of them paints a sequence at 16 bits too; a video of it is 8-bit.
    fs::create_directories(dir / "seq");
    write(dir / "seq" / "f_1.png", gradient(96, 72), OIIO::TypeDesc::UINT16);
    write(dir / "seq" / "f_2.png", gradient(96, 72), OIIO::TypeDesc::UINT16);
    expectPainted(runImpasto("paint " + q(dir / "seq" / "f_%d.png") + " " + q(dir / "seq" / "p_%d.png") + " --quiet"));
    for (const char* name : {"p_0.png", "p_1.png"}) {  // numbered from the first frame, 0
        const ReadBack painted = readBack(dir / "seq" / name);
        EXPECT_EQ(painted.type, OIIO::TypeDesc::UINT16) << name;
        EXPECT_GT(distinctLevels(painted.pixels, 0, 65535.f), 256u) << name;
    }
    // The same gradient at 8 bits paints an 8-bit PNG.
    write(dir / "in8.png", gradient(200, 150), OIIO::TypeDesc::UINT8);
    expectPainted(runImpasto("paint " + q(dir / "in8.png") + " " + q(dir / "out8.png") + " --quiet"));
    const ReadBack eight = readBack(dir / "out8.png");
    EXPECT_EQ(eight.type, OIIO::TypeDesc::UINT8);
    EXPECT_LE(distinctLevels(eight.pixels, 0, 65535.f), 256u);
}

TEST(CliDepth, FloatExrHighlightsStayAboveOneAndAHalf) {
    const fs::path dir = freshDir("depthexr");
    // Linear light: a dim gradient with a bright disc of 4 (an HDR highlight), in a float EXR.
    const int w = 160, h = 120;
    cv::Mat hdr = gradient(w, h) * 0.6;
    const cv::Point centre(100, 60);
    const int radius = 24;
    cv::circle(hdr, centre, radius, cv::Scalar(4.0, 3.5, 3.0), cv::FILLED);
    write(dir / "in.exr", hdr, OIIO::TypeDesc::FLOAT);
    for (const char* style : {"curly", "impressionist"}) {
        const fs::path out = dir / (std::string(style) + ".exr");
        expectPainted(runImpasto("paint " + q(dir / "in.exr") + " " + q(out) + " --quiet --style " + style));
        const ReadBack painted = readBack(out);
        EXPECT_TRUE(painted.type == OIIO::TypeDesc::HALF || painted.type == OIIO::TypeDesc::FLOAT) << style;
        ASSERT_GE(painted.channels, 3);
        // Inside the disc (away from its edge, where strokes from outside reach in) the paint stays bright.
        std::vector<float> reds;
        for (int y = centre.y - radius / 2; y <= centre.y + radius / 2; ++y)
            for (int x = centre.x - radius / 2; x <= centre.x + radius / 2; ++x)
                reds.push_back(painted.pixels.ptr<float>(y)[x * painted.channels]);
        std::sort(reds.begin(), reds.end());
        EXPECT_GT(reds[reds.size() / 2], 1.5f) << style << ": median of the highlight";
        EXPECT_GT(reds[reds.size() / 10], 1.5f) << style << ": tenth percentile of the highlight";
        EXPECT_GT(reds[reds.size() / 2], 3.f) << style << ": the highlight of 4 stays near it";
        // And the dim part stays dim: nothing is lifted to the highlight.
        EXPECT_LT(painted.pixels.ptr<float>(10)[10 * painted.channels], 1.f) << style;
    }
}

TEST(CliDepth, SixteenBitCopyOfAnEightBitPhotoPaintsTheSamePicture) {
    const fs::path dir = freshDir("depthsame");
    cv::Mat photo = cv::imread(testing::photoPath("fruits.jpg"), cv::IMREAD_COLOR);
    ASSERT_FALSE(photo.empty());
    cv::cvtColor(photo, photo, cv::COLOR_BGR2RGB);
    cv::resize(photo, photo, cv::Size(200, 150), 0, 0, cv::INTER_AREA);
    cv::Mat unit;
    photo.convertTo(unit, CV_32F, 1.0 / 255.0);
    write(dir / "in8.png", unit, OIIO::TypeDesc::UINT8);
    write(dir / "in16.png", unit, OIIO::TypeDesc::UINT16);  // every value v * 257: the same colours
    for (const char* style : {"curly", "impressionist"}) {
        const fs::path out8 = dir / (std::string(style) + "8.png"), out16 = dir / (std::string(style) + "16.png");
        expectPainted(runImpasto("paint " + q(dir / "in8.png") + " " + q(out8) + " --quiet --style " + style));
        expectPainted(runImpasto("paint " + q(dir / "in16.png") + " " + q(out16) + " --quiet --style " + style));
        const ReadBack a = readBack(out8), b = readBack(out16);
        ASSERT_EQ(a.type, OIIO::TypeDesc::UINT8);
        ASSERT_EQ(b.type, OIIO::TypeDesc::UINT16);
        cv::Mat diff;
        cv::absdiff(a.pixels, b.pixels, diff);
        diff *= 255.0;
        const cv::Scalar mean = cv::mean(diff);
        // The same strokes: only the 8-bit canvas's rounding (half a level) and its clamp of the
        // relief's light at white differ.
        EXPECT_LT((mean[0] + mean[1] + mean[2]) / 3.0, 0.75) << style;
        double worst = 0;
        cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
        EXPECT_LT(worst, 6.0) << style;
    }
}

}  // namespace
}  // namespace impasto
