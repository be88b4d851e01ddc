// Still-image I/O: every format and sample type the readers meet, the error messages users see, and the
// promise that a failed write never damages what was already on disk.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <opencv2/core.hpp>
#include <unistd.h>

#include "base/error.hpp"
#include "eval/image_metrics.hpp"
#include "io/atomic_file.hpp"
#include "io/image_io.hpp"
#include "io/media_backend.hpp"

namespace fs = std::filesystem;
using namespace impasto;

// OpenImageIO 2.4's PNG reader leaks a message string when libpng long-jumps out of a truncated file;
// that is not ours to fix, and it must not fail sanitizer builds. Ignored in ordinary builds.
extern "C" const char* __lsan_default_suppressions() { return "leak:PNGInput::PngReadCallback\nleak:ImageInput::geterror\n"; }

namespace {

const char* kFruits = "/usr/share/doc/opencv-doc/examples/data/fruits.jpg";

class ImageIoTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() /
               ("impasto-io-" + std::to_string(::getpid()) + "-" + std::string(info->name()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string path(const std::string& name) const { return (dir_ / name).string(); }

    // Names in the folder, so a test can prove no temporary file was left behind.
    std::vector<std::string> listing() const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
        std::sort(names.begin(), names.end());
        return names;
    }

    static std::string readBytes(const std::string& p) {
        std::ifstream in(p, std::ios::binary);
        return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    }

    // Writes raw samples with OpenImageIO itself, to make inputs our own writer never produces.
    template <class T>
    static void writeWithOiio(const std::string& p, int w, int h, int nc, OIIO::TypeDesc type,
                              const std::vector<T>& data, int alphaChannel = -1) {
        auto out = OIIO::ImageOutput::create(p);
        ASSERT_TRUE(out) << OIIO::geterror();
        OIIO::ImageSpec spec(w, h, nc, type);
        spec.alpha_channel = alphaChannel;
        if (alphaChannel >= 0) spec.attribute("oiio:UnassociatedAlpha", 1);
        ASSERT_TRUE(out->open(p, spec)) << out->geterror();
        ASSERT_TRUE(out->write_image(type, data.data())) << out->geterror();
        ASSERT_TRUE(out->close());
    }

    fs::path dir_;
};

// A smooth gradient with a few sharp features: exercises both lossless exactness and JPEG's tolerance.
cv::Mat testPattern(int w = 96, int h = 64) {
    cv::Mat m(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            m.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(x * 255 / (w - 1)), uint8_t(y * 255 / (h - 1)),
                                              uint8_t((x + y) % 2 ? 200 : 60));
    return m;
}

double maxDifference(const cv::Mat& a, const cv::Mat& b) {
    double mx = 0;
    cv::Mat d;
    cv::absdiff(a, b, d);
    cv::minMaxLoc(d.reshape(1), nullptr, &mx);
    return mx;
}

}  // namespace

TEST_F(ImageIoTest, LosslessFormatsRoundTripExactly) {
    const cv::Mat img = testPattern();
    for (const char* ext : {"png", "tif"}) {
        const std::string p = path(std::string("round.") + ext);
        writeImageAtomic(p, img);
        const cv::Mat back = readImageRgb8(p);
        ASSERT_EQ(back.type(), CV_8UC3) << ext;
        ASSERT_EQ(back.size(), img.size()) << ext;
        EXPECT_EQ(maxDifference(back, img), 0.0) << ext;
    }
}

TEST_F(ImageIoTest, ExrStoresLinearLightAndRoundTripsWithinOneLevel) {
    const cv::Mat img = testPattern();
    const std::string p = path("round.exr");
    writeImageAtomic(p, img);
    EXPECT_LE(maxDifference(readImageRgb8(p), img), 1.0);

    // The file itself must hold linear values: sRGB 128 is about 0.216 in linear light.
    cv::Mat grey(4, 4, CV_8UC3, cv::Scalar::all(128));
    writeImageAtomic(p, grey);
    auto in = OIIO::ImageInput::open(p);
    ASSERT_TRUE(in);
    std::vector<float> px(size_t(4 * 4 * in->spec().nchannels));
    ASSERT_TRUE(in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::FLOAT, px.data()));
    EXPECT_NEAR(px[0], 0.2158, 0.002);
}

TEST_F(ImageIoTest, JpegRoundTripIsClose) {
    const std::string p = path("round.jpg");
    cv::Mat img = fs::exists(kFruits) ? readImageRgb8(kFruits) : testPattern();
    writeImageAtomic(p, img);
    const cv::Mat back = readImageRgb8(p);
    ASSERT_EQ(back.size(), img.size());
    EXPECT_LT(meanAbsoluteDifference(back, img), 3.0);  // quality 92
}

TEST_F(ImageIoTest, ReadsTheRealPhotosInRgbOrder) {
    if (!fs::exists(kFruits)) GTEST_SKIP() << "opencv-doc is not installed";
    const cv::Mat fruits = readImageRgb8(kFruits);
    ASSERT_EQ(fruits.type(), CV_8UC3);
    EXPECT_GT(fruits.cols, 100);
    // The photo is dominated by warm fruit: in RGB order the red mean beats the blue mean.
    const cv::Scalar mean = cv::mean(fruits);
    EXPECT_GT(mean[0], mean[2]);
}

TEST_F(ImageIoTest, SixteenBitSamplesBecomeEightBit) {
    const int w = 8, h = 2;
    std::vector<uint16_t> data(size_t(w * h * 3));
    for (int i = 0; i < w * h; ++i)
        for (int c = 0; c < 3; ++c) data[size_t(i * 3 + c)] = uint16_t(((i * 16 + c * 40) % 256) * 257);
    for (const char* name : {"deep.png", "deep.tif"}) {
        writeWithOiio(path(name), w, h, 3, OIIO::TypeDesc::UINT16, data);
        const cv::Mat img = readImageRgb8(path(name));
        for (int i = 0; i < w * h; ++i)
            for (int c = 0; c < 3; ++c)
                ASSERT_EQ(img.ptr<cv::Vec3b>()[i][c], (i * 16 + c * 40) % 256) << name << " pixel " << i;
    }
}

TEST_F(ImageIoTest, FloatIsLinearLightEncodedToSrgbAndClamped) {
    // 0, 0.2140 (sRGB 0.5), 1, 4 (over-bright), -1 (negative) in R; G and B constant.
    const std::vector<float> reds{0.f, 0.2140f, 1.f, 4.f, -1.f};
    std::vector<float> data;
    for (float r : reds) data.insert(data.end(), {r, 0.f, 1.f});
    for (const char* name : {"linear.exr", "linear_float.tif"}) {
        writeWithOiio(path(name), int(reds.size()), 1, 3, OIIO::TypeDesc::FLOAT, data);
        const cv::Mat img = readImageRgb8(path(name));
        const auto* px = img.ptr<cv::Vec3b>();
        EXPECT_EQ(px[0][0], 0) << name;
        EXPECT_NEAR(px[1][0], 128, 1) << name;
        EXPECT_EQ(px[2][0], 255) << name;
        EXPECT_EQ(px[3][0], 255) << name;
        EXPECT_EQ(px[4][0], 0) << name;
        EXPECT_EQ(px[0][2], 255) << name;
    }
    // Half floats take the same path.
    std::vector<uint16_t> halves;
    const cv::Mat f(1, int(data.size()), CV_32F, data.data());
    cv::Mat h;
    f.convertTo(h, CV_16F);
    halves.assign(h.ptr<uint16_t>(), h.ptr<uint16_t>() + data.size());
    writeWithOiio(path("half.exr"), int(reds.size()), 1, 3, OIIO::TypeDesc::HALF, halves);
    EXPECT_NEAR(readImageRgb8(path("half.exr")).ptr<cv::Vec3b>()[1][0], 128, 1);
}

TEST_F(ImageIoTest, GreyIsReplicated) {
    std::vector<uint8_t> data{0, 50, 100, 255};
    writeWithOiio(path("grey.png"), 4, 1, 1, OIIO::TypeDesc::UINT8, data);
    const cv::Mat img = readImageRgb8(path("grey.png"));
    ASSERT_EQ(img.type(), CV_8UC3);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(img.ptr<cv::Vec3b>()[i], cv::Vec3b::all(data[size_t(i)]));
}

TEST_F(ImageIoTest, AlphaIsCompositedOverWhite) {
    // Grey + alpha: opaque black, transparent black, half-transparent black.
    std::vector<uint8_t> ga{0, 255, 0, 0, 0, 128};
    writeWithOiio(path("ga.png"), 3, 1, 2, OIIO::TypeDesc::UINT8, ga, 1);
    const cv::Mat g = readImageRgb8(path("ga.png"));
    EXPECT_EQ(g.ptr<cv::Vec3b>()[0], cv::Vec3b::all(0));
    EXPECT_EQ(g.ptr<cv::Vec3b>()[1], cv::Vec3b::all(255));
    // Half black over white in linear light is half the light: about sRGB 188, not the naive 128.
    EXPECT_NEAR(g.ptr<cv::Vec3b>()[2][0], 188, 2);

    // RGBA written by our own writer reads back the same way.
    cv::Mat rgba(1, 2, CV_8UC4);
    rgba.at<cv::Vec4b>(0, 0) = {200, 10, 30, 255};
    rgba.at<cv::Vec4b>(0, 1) = {200, 10, 30, 0};
    for (const char* name : {"rgba.png", "rgba.tif", "rgba.exr"}) {
        writeImageAtomic(path(name), rgba);
        const cv::Mat c = readImageRgb8(path(name));
        EXPECT_LE(cv::norm(cv::Vec3i(c.ptr<cv::Vec3b>()[0]) - cv::Vec3i(200, 10, 30)), 1.8) << name;
        EXPECT_EQ(c.ptr<cv::Vec3b>()[1], cv::Vec3b::all(255)) << name;
    }
}

TEST_F(ImageIoTest, JpegDropsAlpha) {
    cv::Mat rgba(8, 8, CV_8UC4, cv::Scalar(10, 120, 230, 255));
    writeImageAtomic(path("a.jpg"), rgba);
    auto in = OIIO::ImageInput::open(path("a.jpg"));
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().nchannels, 3);
}

TEST_F(ImageIoTest, CmykTiffBecomesRgb) {
    // Pure red, stored as CMYK separations by OpenImageIO's TIFF writer.
    std::vector<uint8_t> red{255, 0, 0, 255, 0, 0};
    auto out = OIIO::ImageOutput::create(path("cmyk.tif"));
    OIIO::ImageSpec spec(2, 1, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("tiff:ColorSpace", "CMYK");
    ASSERT_TRUE(out->open(path("cmyk.tif"), spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, red.data()));
    ASSERT_TRUE(out->close());
    const cv::Mat img = readImageRgb8(path("cmyk.tif"));
    EXPECT_LE(cv::norm(cv::Vec3i(img.ptr<cv::Vec3b>()[0]) - cv::Vec3i(255, 0, 0)), 3.0);
}

TEST_F(ImageIoTest, MissingFileSaysSo) {
    const std::string p = path("nothing.png");
    try {
        readImageRgb8(p);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()), "cannot read '" + p + "': no such file");
        EXPECT_EQ(e.exitCode(), 1);
    }
}

TEST_F(ImageIoTest, EmptyGarbageAndTruncatedFilesAreErrorsNamingTheFile) {
    std::ofstream(path("empty.png")).close();
    std::ofstream(path("garbage.png")) << "this is not a PNG file at all";
    // A real PNG cut to a third of its bytes: the header is fine, the pixel data is not.
    writeImageAtomic(path("whole.png"), testPattern(256, 256));
    const std::string whole = readBytes(path("whole.png"));
    std::ofstream(path("truncated.png"), std::ios::binary).write(whole.data(), std::streamsize(whole.size() / 3));

    if (fs::exists(kFruits)) {
        const std::string jpeg = readBytes(kFruits);
        std::ofstream(path("truncated.jpg"), std::ios::binary).write(jpeg.data(), std::streamsize(jpeg.size() / 3));
    } else {
        fs::copy_file(path("truncated.png"), path("truncated.jpg"));
    }

    for (const char* name : {"empty.png", "garbage.png", "truncated.png", "truncated.jpg"}) {
        const std::string p = path(name);
        try {
            readImageRgb8(p);
            ADD_FAILURE() << name << " was read";
        } catch (const Error& e) {
            const std::string msg = e.what();
            EXPECT_EQ(msg.rfind("cannot read '" + p + "': ", 0), 0u) << msg;
            EXPECT_GT(msg.size(), ("cannot read '" + p + "': ").size()) << msg;
            EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        }
    }
    EXPECT_THROW(readImageRgb8(dir_.string()), Error);  // a folder
}

TEST_F(ImageIoTest, FailedWritesLeaveTheExistingFileAndNoTemporaries) {
    const std::string target = path("keep.png");
    writeImageAtomic(target, testPattern());
    const std::string before = readBytes(target);

    EXPECT_THROW(writeImageAtomic(target, cv::Mat()), Error);                         // nothing to write
    EXPECT_THROW(writeImageAtomic(target, cv::Mat(4, 4, CV_16UC3)), Error);            // unsupported type
    EXPECT_THROW(writeImageAtomic(path("keep.xyz"), testPattern()), UsageError);     // unknown format
    EXPECT_THROW(writeImageAtomic(path("no/such/dir/x.png"), testPattern()), Error);  // missing folder
    EXPECT_EQ(readBytes(target), before);
    EXPECT_EQ(listing(), std::vector<std::string>{"keep.png"});

    // A successful overwrite replaces the bytes and also leaves nothing else behind.
    writeImageAtomic(target, testPattern(40, 30));
    EXPECT_EQ(readImageRgb8(target).size(), cv::Size(40, 30));
    EXPECT_EQ(listing(), std::vector<std::string>{"keep.png"});
}

TEST_F(ImageIoTest, WriteIntoReadOnlyFolderFailsCleanly) {
    if (::geteuid() == 0) GTEST_SKIP() << "root ignores folder permissions";
    const fs::path ro = dir_ / "ro";
    fs::create_directories(ro);
    const std::string target = (ro / "keep.png").string();
    writeImageAtomic(target, testPattern());
    const std::string before = readBytes(target);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(writeImageAtomic(target, testPattern(10, 10)), Error);
    fs::permissions(ro, fs::perms::owner_all);
    EXPECT_EQ(readBytes(target), before);
    EXPECT_EQ(std::distance(fs::directory_iterator(ro), fs::directory_iterator()), 1);
}

TEST_F(ImageIoTest, OutputPathIsCheckedBeforeAnyWork) {
    try {
        checkImageOutputPath(path("out.xyz"));
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()), "unknown output format '.xyz' for '" + path("out.xyz") + "'");
        EXPECT_EQ(e.exitCode(), 2);
    }
    const std::string missing = path("absent/out.png");
    try {
        checkImageOutputPath(missing);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  "cannot write '" + missing + "': folder '" + path("absent") + "' does not exist");
        EXPECT_EQ(e.exitCode(), 1);
    }
    EXPECT_THROW(checkImageOutputPath(path("noextension")), UsageError);
    EXPECT_NO_THROW(checkImageOutputPath(path("fine.png")));
    EXPECT_NO_THROW(checkImageOutputPath(path("fine.EXR")));
    EXPECT_TRUE(listing().empty());  // checking created nothing
}

TEST(ImagePaths, StillImagesByExtensionButNotVideos) {
    for (const char* p : {"a.png", "b.JPG", "c/d.tif", "e.exr", "f.jpeg", "g.webp", "h.bmp"})
        EXPECT_TRUE(isImagePath(p)) << p;
    for (const char* p : {"a.mp4", "b.avi", "c.mov", "d.mkv", "e.txt", "noext", "dir.png/x", ".png"})
        EXPECT_FALSE(isImagePath(p)) << p;
}

TEST_F(ImageIoTest, TextIsWrittenAtomically) {
    const std::string p = path("t.json");
    writeTextAtomic(p, "{\"a\": 1}\n");
    writeTextAtomic(p, "{\"a\": 2}\n");
    EXPECT_EQ(readBytes(p), "{\"a\": 2}\n");
    EXPECT_THROW(writeTextAtomic(path("missing/t.json"), "x"), Error);
    EXPECT_EQ(listing(), std::vector<std::string>{"t.json"});

    {
        AtomicFile abandoned(path("never.csv"));
        std::ofstream(abandoned.tempPath()) << "half";
    }  // not committed: the temporary goes, the target never appears
    EXPECT_EQ(listing(), std::vector<std::string>{"t.json"});
}

// The common stills go through libpng/libjpeg without the media module (io/png_jpeg.hpp): on the real
// photos of both formats they read as the module's OpenImageIO reads them, and a PNG written either way
// is the same file.
TEST_F(ImageIoTest, CommonStillsReadAndWriteAsTheMediaModuleDoes) {
    const std::string data = "/usr/share/doc/opencv-doc/examples/data/";
    int compared = 0;
    for (const char* name : {"fruits.jpg", "baboon.jpg", "HappyFish.jpg", "lena.jpg", "building.jpg", "messi5.jpg",
                             "starry_night.jpg", "box.png", "pic1.png", "graf1.png", "rubberwhale1.png", "smarties.png"}) {
        const std::string path = data + name;
        if (!fs::exists(path)) continue;
        const cv::Mat common = readImageRgb8(path), media = mediaBackend().readImageRgb8(path);
        ASSERT_EQ(common.size(), media.size()) << name;
        EXPECT_EQ(cv::norm(common, media, cv::NORM_INF), 0.0) << name;
        // The common PNG writer's file, read back by OpenImageIO, and the media module's, read back by
        // the common reader, hold the same pixels.
        const std::string a = (dir_ / "common.png").string(), b = (dir_ / "media.png").string();
        writeImageAtomic(a, common);
        mediaBackend().writeImageAtomic(b, common);
        EXPECT_EQ(cv::norm(mediaBackend().readImageRgb8(a), common, cv::NORM_INF), 0.0) << name;
        EXPECT_EQ(cv::norm(readImageRgb8(b), common, cv::NORM_INF), 0.0) << name;
        ++compared;
    }
    EXPECT_GE(compared, 10);
}


TEST_F(ImageIoTest, WideReadsKeepSixteenBitsAndHighlightsAboveWhite) {
    // 8 bits or fewer: nothing wide to read (readImageRgb8 reads those exactly).
    ASSERT_NO_THROW(writeImageAtomic(path("eight.png"), testPattern()));
    EXPECT_TRUE(readImageWide(path("eight.png")).empty());
    // 16-bit integers: the encoded value itself on 0..255, every one of the 65,536 levels apart.
    const int w = 64, h = 4;
    std::vector<uint16_t> words(size_t(w * h * 3));
    for (size_t i = 0; i < words.size(); ++i) words[i] = uint16_t(i * 257 + 3);
    for (const char* name : {"sixteen.png", "sixteen.tif"}) {
        writeWithOiio(path(name), w, h, 3, OIIO::TypeDesc::UINT16, words);
        const cv::Mat wide = readImageWide(path(name));
        ASSERT_EQ(wide.type(), CV_32FC3) << name;
        for (size_t i = 0; i < words.size(); ++i)
            ASSERT_NEAR(wide.ptr<float>()[i], float(words[i]) / 65535.f * 255.f, 1e-3f) << name << " sample " << i;
    }
    // Float: linear light on along the sRGB curve, past 255 above white.
    const std::vector<float> linear{0.f, 0.5f, 1.f, 4.f, 2.f, 0.25f};
    writeWithOiio(path("bright.exr"), 2, 1, 3, OIIO::TypeDesc::FLOAT, linear);
    const cv::Mat wide = readImageWide(path("bright.exr"));
    ASSERT_EQ(wide.type(), CV_32FC3);
    EXPECT_NEAR(wide.ptr<float>()[2], 255.f, 0.01f);
    EXPECT_NEAR(wide.ptr<float>()[3], (1.055f * std::pow(4.f, 1.f / 2.4f) - 0.055f) * 255.f, 0.01f);
    EXPECT_GT(wide.ptr<float>()[3], wide.ptr<float>()[4]);
    EXPECT_GT(wide.ptr<float>()[4], 255.f);
}

TEST_F(ImageIoTest, WideWritesRoundTripAtTheirFormatsDepth) {
    EXPECT_EQ(wideOutputDepth("a.png"), ImageDepth::Sixteen);
    EXPECT_EQ(wideOutputDepth("a.TIF"), ImageDepth::Sixteen);
    EXPECT_EQ(wideOutputDepth("a.exr"), ImageDepth::Float);
    EXPECT_EQ(wideOutputDepth("a.jpg"), ImageDepth::Eight);
    cv::Mat image(3, 5, CV_32FC3);
    for (int i = 0; i < 15 * 3; ++i) image.ptr<float>()[i] = float(i) / 44.f * 1.8f;  // up to 1.8: above white
    for (const char* name : {"wide.png", "wide.tif", "wide.exr"}) {
        ASSERT_NO_THROW(writeWideImageAtomic(path(name), image)) << name;
        const cv::Mat back = readImageWide(path(name));
        ASSERT_EQ(back.type(), CV_32FC3) << name;
        const bool floats = std::string(name).ends_with(".exr");
        for (int i = 0; i < 15 * 3; ++i) {
            const float want = floats ? image.ptr<float>()[i] : std::min(image.ptr<float>()[i], 1.f);
            // Half floats keep 11 bits; 16-bit integers 1/65535.
            ASSERT_NEAR(back.ptr<float>()[i] / 255.f, want, floats ? want * 2e-3f + 1e-4f : 1e-4f) << name << " " << i;
        }
    }
    EXPECT_THROW(writeWideImageAtomic(path("wide.jpg"), image), UsageError);
    EXPECT_EQ(listing(), (std::vector<std::string>{"wide.exr", "wide.png", "wide.tif"}));
}
