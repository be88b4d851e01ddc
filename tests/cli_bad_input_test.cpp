// The bad-input corpus: `impasto paint` fed damaged files, odd images, impossible outputs and
// typos. Every input is made here, in a fresh folder per case (no committed binaries), and every case checks
// the rules of the command line:
// - usage errors exit 2, runtime errors exit 1, valid odd inputs (1x1, grey, 16-bit ...) exit 0; never a
//   signal, abort or uncaught exception (the exit code is always 0, 1 or 2);
// - a failure says exactly one line on stderr, beginning "impasto: ", naming the problem and the file;
// - no partial output: nothing at the output path, no temporary left in the output folder;
// - an existing output is left byte-identical when a run fails;
// - a video that breaks mid-way keeps the frames painted so far in a playable file and says how many.
#include <dlfcn.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <gtest/gtest.h>

#if __has_include(<jpeglib.h>)
#include <jpeglib.h>
#define IMPASTO_HAVE_JPEGLIB_H 1
#endif

#include "io/image_io.hpp"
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

// A small, real photo (so the painter has edges to follow): fruits.jpg at 64x48, RGB.
cv::Mat smallPhoto(cv::Size size = {64, 48}) { return testing::loadPhoto("fruits.jpg", size); }

void writeBytes(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary) << bytes;
}

void writePngRgb(const fs::path& p, const cv::Mat& rgb) {
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    ASSERT_TRUE(cv::imwrite(p.string(), bgr)) << p;
}

// Through OpenImageIO, for what OpenCV cannot write (grey+alpha, float EXR, CMYK TIFF).
void writeOiio(const fs::path& p, const OIIO::ImageSpec& spec, const std::vector<float>& pixels) {
    auto out = OIIO::ImageOutput::create(p.string());
    ASSERT_TRUE(out) << OIIO::geterror();
    ASSERT_TRUE(out->open(p.string(), spec)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data())) << out->geterror();
    ASSERT_TRUE(out->close()) << out->geterror();
}

// The photo's pixels as floats in [0, 1], `channels` per pixel: 1 grey, 2 grey+alpha, 3 RGB, 4 RGBA.
std::vector<float> photoFloats(const cv::Mat& rgb, int channels) {
    cv::Mat grey;
    cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
    std::vector<float> v;
    for (int y = 0; y < rgb.rows; ++y)
        for (int x = 0; x < rgb.cols; ++x) {
            const cv::Vec3b c = rgb.at<cv::Vec3b>(y, x);
            const float alpha = 0.5f + 0.5f * float(x) / float(rgb.cols);
            if (channels <= 2) v.push_back(grey.at<uint8_t>(y, x) / 255.f);
            else for (int ch = 0; ch < 3; ++ch) v.push_back(c[ch] / 255.f);
            if (channels == 2 || channels == 4) v.push_back(alpha);
        }
    return v;
}

// The names in a folder: what a run left behind, temporaries included (they start with a dot).
std::set<std::string> namesIn(const fs::path& dir) {
    std::set<std::string> found;
    for (auto& e : fs::directory_iterator(dir)) found.insert(e.path().filename().string());
    return found;
}

void expectOnly(const fs::path& dir, const std::set<std::string>& names) {
    EXPECT_EQ(namesIn(dir), names) << "in " << dir;
}

void expectNoSignal(const testing::CliRun& r) {
    // IMPASTO_SHOW_ERRORS=1 prints what each case said.
    if (std::getenv("IMPASTO_SHOW_ERRORS"))
        std::printf("    -> exit %d: %s%s", r.exitCode, r.err.c_str(), r.err.empty() || r.err.back() != '\n' ? "\n" : "");
    EXPECT_TRUE(r.exitCode == 0 || r.exitCode == 1 || r.exitCode == 2)
        << "exit " << r.exitCode << " (a signal or an abort?): " << r.err;
}

// Exactly one line, "impasto: ...", with every one of `mentions` in it.
void expectOneLineError(const testing::CliRun& r, int code, std::initializer_list<std::string> mentions) {
    expectNoSignal(r);
    EXPECT_EQ(r.exitCode, code) << r.err;
    EXPECT_EQ(lineCount(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("impasto: ", 0), 0u) << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    for (const auto& m : mentions)
        EXPECT_NE(r.err.find(m), std::string::npos) << "expected '" << m << "' in: " << r.err;
}

// A valid input paints: exit 0, nothing on stderr (with -q), and an image of the expected size.
void expectPaints(const testing::CliRun& r, const fs::path& out, cv::Size size) {
    expectNoSignal(r);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "");
    cv::Mat painted = readImageRgb8(out.string());
    EXPECT_EQ(painted.size(), size);
}

int countFrames(const fs::path& video) {
    auto source = FrameSource::open(video.string());
    cv::Mat f;
    int n = 0;
    while (source->read(f)) ++n;
    EXPECT_FALSE(source->endedEarly()) << video << " is not a complete video";
    return n;
}

// 12 frames of a camera moving over fruits.jpg, written as MJPEG AVI (every frame a key frame, so a cut
// or a damaged chunk loses only what it touches).
fs::path writeTestClip(const fs::path& dir, int frames = 12) {
    fs::path clip = dir / "clip.avi";
    testing::writeClip(testing::makeKnownMotionClip(testing::photoPath("fruits.jpg"), {96, 72}, frames).frames,
                       clip.string(), 10.0);
    return clip;
}

const std::string kPrecious = "precious bytes that a failed run must not touch";

// ---------------------------------------------------------------------------------------------------------
// Damaged and unreadable files: exit 1, the file named, nothing written.

TEST(CliBadInput, ZeroByteImage) {
    fs::path dir = freshDir("bad_zero_image");
    writeBytes(dir / "empty.png", "");
    writeBytes(dir / "out.png", kPrecious);
    expectOneLineError(runImpasto("paint " + q(dir / "empty.png") + " " + q(dir / "out.png")), 1,
                       {"empty.png", "empty"});
    EXPECT_EQ(readFile(dir / "out.png"), kPrecious);
    expectOnly(dir, {"empty.png", "out.png"});
}

TEST(CliBadInput, ZeroByteVideo) {
    fs::path dir = freshDir("bad_zero_video");
    writeBytes(dir / "empty.mp4", "");
    expectOneLineError(runImpasto("paint " + q(dir / "empty.mp4") + " " + q(dir / "out.mp4")), 1,
                       {"empty.mp4", "empty"});
    expectOnly(dir, {"empty.mp4"});
}

TEST(CliBadInput, TruncatedPng) {
    fs::path dir = freshDir("bad_trunc_png");
    writePngRgb(dir / "full.png", smallPhoto());
    std::string bytes = readFile(dir / "full.png");
    writeBytes(dir / "cut.png", bytes.substr(0, bytes.size() / 2));
    fs::remove(dir / "full.png");
    expectOneLineError(runImpasto("paint " + q(dir / "cut.png") + " " + q(dir / "out.png")), 1, {"cut.png"});
    expectOnly(dir, {"cut.png"});
}

TEST(CliBadInput, TruncatedJpeg) {
    fs::path dir = freshDir("bad_trunc_jpeg");
    cv::Mat bgr;
    cv::cvtColor(smallPhoto(), bgr, cv::COLOR_RGB2BGR);
    ASSERT_TRUE(cv::imwrite((dir / "full.jpg").string(), bgr));
    std::string bytes = readFile(dir / "full.jpg");
    writeBytes(dir / "cut.jpg", bytes.substr(0, bytes.size() / 2));
    fs::remove(dir / "full.jpg");
    writeBytes(dir / "out.png", kPrecious);
    expectOneLineError(runImpasto("paint " + q(dir / "cut.jpg") + " " + q(dir / "out.png")), 1, {"cut.jpg"});
    EXPECT_EQ(readFile(dir / "out.png"), kPrecious);
    expectOnly(dir, {"cut.jpg", "out.png"});
}

TEST(CliBadInput, TextFileNamedPng) {
    fs::path dir = freshDir("bad_text_png");
    writeBytes(dir / "notes.png", "this is not a png\n");
    expectOneLineError(runImpasto("paint " + q(dir / "notes.png") + " " + q(dir / "out.png")), 1, {"notes.png"});
    expectOnly(dir, {"notes.png"});
}

TEST(CliBadInput, TextFileNamedMp4) {
    fs::path dir = freshDir("bad_text_mp4");
    writeBytes(dir / "text.mp4", "not a video at all, just some words\n");
    writeBytes(dir / "out.mp4", kPrecious);
    expectOneLineError(runImpasto("paint " + q(dir / "text.mp4") + " " + q(dir / "out.mp4")), 1,
                       {"text.mp4", "not a video"});
    EXPECT_EQ(readFile(dir / "out.mp4"), kPrecious);
    expectOnly(dir, {"text.mp4", "out.mp4"});
}

TEST(CliBadInput, VideoWithZeroFrames) {
    fs::path dir = freshDir("bad_zero_frames");
    {
        // A valid AVI header with no frame after it: the writer opened and closed.
        cv::VideoWriter w((dir / "none.avi").string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
                          10.0, {64, 48}, true);
        ASSERT_TRUE(w.isOpened());
    }
    ASSERT_GT(fs::file_size(dir / "none.avi"), 0u);
    expectOneLineError(runImpasto("paint " + q(dir / "none.avi") + " " + q(dir / "out.avi")), 1,
                       {"none.avi", "no frames"});
    expectOnly(dir, {"none.avi"});
}

// Cut at 60% of its bytes: the frames before the cut are painted and kept in a playable file, and the
// one line says how many; exit 1 because the input was damaged.
TEST(CliBadInput, VideoTruncatedMidStream) {
    fs::path dir = freshDir("bad_trunc_video");
    fs::path clip = writeTestClip(dir);
    std::string bytes = readFile(clip);
    writeBytes(dir / "cut.avi", bytes.substr(0, bytes.size() * 6 / 10));
    fs::remove(clip);
    auto r = runImpasto("paint " + q(dir / "cut.avi") + " " + q(dir / "out.avi") + " -q");
    expectOneLineError(r, 1, {"cut.avi", "ended after", "out.avi"});
    int painted = countFrames(dir / "out.avi");
    EXPECT_GT(painted, 3);
    EXPECT_LT(painted, 12);
    EXPECT_NE(r.err.find("ended after " + std::to_string(painted) + " frame"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(std::to_string(painted) + " painted frame"), std::string::npos) << r.err;
    expectOnly(dir, {"cut.avi", "out.avi"});
}

// Garbage over a stretch in the middle of the stream. What FFmpeg makes of it is its business (it may
// conceal the damage, skip the frames or stop there); ours is that the run ends cleanly, keeps a playable
// file of what it painted, and, when frames were lost, says how many were painted.
TEST(CliBadInput, VideoCorruptInTheMiddle) {
    fs::path dir = freshDir("bad_corrupt_video");
    fs::path clip = writeTestClip(dir);
    std::string bytes = readFile(clip);
    const size_t from = bytes.size() * 45 / 100, to = bytes.size() * 60 / 100;
    uint32_t x = 12345;
    for (size_t i = from; i < to; ++i) {
        x = x * 1664525u + 1013904223u;  // a fixed pseudo-random fill: the same damage on every run
        bytes[i] = char(x >> 24);
    }
    writeBytes(dir / "broken.avi", bytes);
    fs::remove(clip);
    auto r = runImpasto("paint " + q(dir / "broken.avi") + " " + q(dir / "out.avi") + " -q");
    expectNoSignal(r);
    ASSERT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.err;
    int painted = countFrames(dir / "out.avi");
    EXPECT_GT(painted, 3);
    if (r.exitCode == 1) {
        expectOneLineError(r, 1, {"broken.avi", "truncated or corrupt", "out.avi"});
        EXPECT_NE(r.err.find(std::to_string(painted) + " painted frame"), std::string::npos) << r.err;
    } else {
        EXPECT_EQ(r.err, "");
        EXPECT_EQ(painted, 12);
    }
    expectOnly(dir, {"broken.avi", "out.avi"});
}

TEST(CliBadInput, UnknownInputExtensionWithGarbage) {
    fs::path dir = freshDir("bad_unknown_ext_in");
    writeBytes(dir / "data.qqq", std::string(4096, '\x5a'));
    expectOneLineError(runImpasto("paint " + q(dir / "data.qqq") + " " + q(dir / "out.png")), 1, {"data.qqq"});
    expectOnly(dir, {"data.qqq"});
}

// A still whose name says nothing of its format (another extension, or none) is read by its content: it
// paints as the one image it is, not as a "clip of several frames" (FFmpeg would open it as png_pipe).
TEST(CliBadInput, UnknownInputExtensionHoldingAnImage) {
    fs::path dir = freshDir("odd_unknown_ext_in");
    writePngRgb(dir / "in.png", smallPhoto());
    fs::rename(dir / "in.png", dir / "picture.qqq");
    expectPaints(runImpasto("paint " + q(dir / "picture.qqq") + " " + q(dir / "out.png") + " -q"), dir / "out.png",
                 {64, 48});
    cv::Mat bgr;
    cv::cvtColor(smallPhoto(), bgr, cv::COLOR_RGB2BGR);
    ASSERT_TRUE(cv::imwrite((dir / "in.jpg").string(), bgr));
    fs::rename(dir / "in.jpg", dir / "photo");
    expectPaints(runImpasto("paint " + q(dir / "photo") + " " + q(dir / "out2.png") + " -q"), dir / "out2.png",
                 {64, 48});
    expectOnly(dir, {"picture.qqq", "photo", "out.png", "out2.png"});
}

TEST(CliBadInput, MissingInput) {
    fs::path dir = freshDir("bad_missing");
    writeBytes(dir / "out.png", kPrecious);
    expectOneLineError(runImpasto("paint " + q(dir / "nope.jpg") + " " + q(dir / "out.png")), 1,
                       {"nope.jpg", "no such file"});
    EXPECT_EQ(readFile(dir / "out.png"), kPrecious);
    expectOnly(dir, {"out.png"});
}

TEST(CliBadInput, PatternMatchingNothing) {
    fs::path dir = freshDir("bad_pattern_none");
    expectOneLineError(runImpasto("paint " + q(dir / "f_%04d.png") + " " + q(dir / "out.mp4")), 1,
                       {"f_%04d.png", "no files match"});
    expectOnly(dir, {});
}

TEST(CliBadInput, FolderWithNoImages) {
    fs::path dir = freshDir("bad_folder_empty");
    fs::create_directories(dir / "in");
    writeBytes(dir / "in" / "readme.txt", "no pictures here");
    expectOneLineError(runImpasto("paint " + q(dir / "in") + " " + q(dir / "out.mp4")), 1,
                       {"in", "holds no images"});
    expectOnly(dir, {"in"});
}

// The second image is another size: refused with both sizes and the file named; the frame painted before
// it is kept in a playable video, as for a clip that breaks mid-way.
TEST(CliBadInput, FolderWithMixedSizes) {
    fs::path dir = freshDir("bad_folder_mixed");
    fs::create_directories(dir / "in");
    writePngRgb(dir / "in" / "f1.png", smallPhoto({64, 48}));
    writePngRgb(dir / "in" / "f2.png", smallPhoto({32, 24}));
    auto r = runImpasto("paint " + q(dir / "in") + " " + q(dir / "out.avi") + " -q");
    expectOneLineError(r, 1, {"f2.png", "32x24", "64x48", "1 painted frame", "out.avi"});
    EXPECT_EQ(countFrames(dir / "out.avi"), 1);
    expectOnly(dir, {"in", "out.avi"});
}

// An unreadable image in the middle of a sequence: the same rule as a corrupt video.
TEST(CliBadInput, SequenceWithADamagedFrame) {
    fs::path dir = freshDir("bad_sequence_damaged");
    writePngRgb(dir / "f_000.png", smallPhoto());
    writePngRgb(dir / "f_001.png", smallPhoto());
    writeBytes(dir / "f_002.png", "damaged");
    writePngRgb(dir / "f_003.png", smallPhoto());
    fs::create_directories(dir / "out");
    auto r = runImpasto("paint " + q(dir / "f_%03d.png") + " " + q(dir / "out" / "p_%03d.png") + " -q");
    expectOneLineError(r, 1, {"f_002.png", "2 painted frames"});
    expectOnly(dir / "out", {"p_000.png", "p_001.png"});
}

// ---------------------------------------------------------------------------------------------------------
// Odd but valid images: they paint (exit 0) at their own size.

void paintsAtItsSize(const std::string& name, cv::Size size) {
    fs::path dir = freshDir("odd_" + name);
    cv::Mat img(size, CV_8UC3);
    cv::randu(img, 0, 255);
    writePngRgb(dir / "in.png", img);
    auto r = runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "out.png") + " -q");
    expectPaints(r, dir / "out.png", size);
    expectOnly(dir, {"in.png", "out.png"});
}

TEST(CliBadInput, OneByOneImage) { paintsAtItsSize("1x1", {1, 1}); }
TEST(CliBadInput, TwoByTwoImage) { paintsAtItsSize("2x2", {2, 2}); }
TEST(CliBadInput, ThreeBySevenImage) { paintsAtItsSize("3x7", {3, 7}); }

TEST(CliBadInput, OneByOneUpscaledWithSize) {
    fs::path dir = freshDir("odd_1x1_size");
    writePngRgb(dir / "in.png", cv::Mat(1, 1, CV_8UC3, cv::Scalar(200, 40, 10)));
    expectPaints(runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "out.png") + " -q --size 32x24"),
                 dir / "out.png", {32, 24});
}

TEST(CliBadInput, ImpressionistOnATinyImage) {
    fs::path dir = freshDir("odd_tiny_impressionist");
    writePngRgb(dir / "in.png", smallPhoto({3, 7}));
    expectPaints(runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "out.png") + " -q --style impressionist"),
                 dir / "out.png", {3, 7});
}

// One pixel wider than the device's maxImageDimension2D (16384 on lavapipe): refused with a line naming the
// limit, before any painting; --size paints it smaller.
TEST(CliBadInput, ImageWiderThanTheDeviceLimit) {
    fs::path dir = freshDir("bad_too_wide");
    const uint32_t limit = testing::validatedContext().properties().limits.maxImageDimension2D;
    cv::Mat wide(2, int(limit) + 1, CV_8UC3, cv::Scalar(30, 120, 200));
    writePngRgb(dir / "wide.png", wide);
    writeBytes(dir / "out.png", kPrecious);
    auto r = runImpasto("paint " + q(dir / "wide.png") + " " + q(dir / "out.png"));
    expectOneLineError(r, 1, {"wide.png", std::to_string(limit + 1) + "x2", std::to_string(limit), "--size"});
    EXPECT_EQ(readFile(dir / "out.png"), kPrecious);
    expectOnly(dir, {"wide.png", "out.png"});
    expectPaints(runImpasto("paint " + q(dir / "wide.png") + " " + q(dir / "out.png") + " -q --size 64x8"),
                 dir / "out.png", {64, 8});
}

TEST(CliBadInput, SixteenBitPng) {
    fs::path dir = freshDir("fmt_png16");
    cv::Mat rgb16, bgr16;
    smallPhoto().convertTo(rgb16, CV_16UC3, 257.0);
    cv::cvtColor(rgb16, bgr16, cv::COLOR_RGB2BGR);
    ASSERT_TRUE(cv::imwrite((dir / "in.png").string(), bgr16));
    expectPaints(runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "out.png") + " -q"), dir / "out.png",
                 {64, 48});
}

TEST(CliBadInput, SixteenBitTiff) {
    fs::path dir = freshDir("fmt_tif16");
    cv::Mat rgb16, bgr16;
    smallPhoto().convertTo(rgb16, CV_16UC3, 257.0);
    cv::cvtColor(rgb16, bgr16, cv::COLOR_RGB2BGR);
    ASSERT_TRUE(cv::imwrite((dir / "in.tif").string(), bgr16));
    expectPaints(runImpasto("paint " + q(dir / "in.tif") + " " + q(dir / "out.png") + " -q"), dir / "out.png",
                 {64, 48});
}

TEST(CliBadInput, FloatExr) {
    fs::path dir = freshDir("fmt_exr");
    cv::Mat rgb = smallPhoto();
    std::vector<float> v = photoFloats(rgb, 3);
    for (float& c : v) c = c * c * 1.5f;  // linear light, some of it brighter than 1
    writeOiio(dir / "in.exr", OIIO::ImageSpec(rgb.cols, rgb.rows, 3, OIIO::TypeDesc::FLOAT), v);
    expectPaints(runImpasto("paint " + q(dir / "in.exr") + " " + q(dir / "out.png") + " -q"), dir / "out.png",
                 {64, 48});
}

TEST(CliBadInput, GreyPng) {
    fs::path dir = freshDir("fmt_grey");
    cv::Mat grey;
    cv::cvtColor(smallPhoto(), grey, cv::COLOR_RGB2GRAY);
    ASSERT_TRUE(cv::imwrite((dir / "in.png").string(), grey));
    expectPaints(runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "out.png") + " -q"), dir / "out.png",
                 {64, 48});
}

TEST(CliBadInput, GreyAlphaPng) {
    fs::path dir = freshDir("fmt_grey_alpha");
    cv::Mat rgb = smallPhoto();
    OIIO::ImageSpec spec(rgb.cols, rgb.rows, 2, OIIO::TypeDesc::UINT8);
    spec.channelnames = {"Y", "A"};
    spec.alpha_channel = 1;
    spec.attribute("oiio:UnassociatedAlpha", 1);
    writeOiio(dir / "in.png", spec, photoFloats(rgb, 2));
    expectPaints(runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "out.png") + " -q"), dir / "out.png",
                 {64, 48});
}

TEST(CliBadInput, RgbaPng) {
    fs::path dir = freshDir("fmt_rgba");
    cv::Mat rgb = smallPhoto();
    OIIO::ImageSpec spec(rgb.cols, rgb.rows, 4, OIIO::TypeDesc::UINT8);
    spec.alpha_channel = 3;
    spec.attribute("oiio:UnassociatedAlpha", 1);
    writeOiio(dir / "in.png", spec, photoFloats(rgb, 4));
    expectPaints(runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "out.png") + " -q"), dir / "out.png",
                 {64, 48});
}

// OpenImageIO and OpenCV write JPEG with 1 or 3 channels only, so a CMYK JPEG is made with libjpeg itself,
// opened at run time (libjpeg62-turbo is there: OpenCV and OpenImageIO use it) and driven through the
// declarations of jpeglib.h. Inks are stored inverted, as Adobe's APP14 files (the common CMYK JPEGs) do.
#ifdef IMPASTO_HAVE_JPEGLIB_H
bool writeCmykJpeg(const fs::path& path, const cv::Mat& rgb) {
    void* lib = ::dlopen("libjpeg.so.62", RTLD_NOW | RTLD_LOCAL);
    if (!lib) return false;
    auto sym = [&](const char* n) { return ::dlsym(lib, n); };
    auto stdError = reinterpret_cast<jpeg_error_mgr* (*)(jpeg_error_mgr*)>(sym("jpeg_std_error"));
    auto create = reinterpret_cast<void (*)(j_compress_ptr, int, size_t)>(sym("jpeg_CreateCompress"));
    auto dest = reinterpret_cast<void (*)(j_compress_ptr, FILE*)>(sym("jpeg_stdio_dest"));
    auto defaults = reinterpret_cast<void (*)(j_compress_ptr)>(sym("jpeg_set_defaults"));
    auto quality = reinterpret_cast<void (*)(j_compress_ptr, int, boolean)>(sym("jpeg_set_quality"));
    auto start = reinterpret_cast<void (*)(j_compress_ptr, boolean)>(sym("jpeg_start_compress"));
    auto writeLines = reinterpret_cast<JDIMENSION (*)(j_compress_ptr, JSAMPARRAY, JDIMENSION)>(sym("jpeg_write_scanlines"));
    auto finish = reinterpret_cast<void (*)(j_compress_ptr)>(sym("jpeg_finish_compress"));
    auto destroy = reinterpret_cast<void (*)(j_compress_ptr)>(sym("jpeg_destroy_compress"));
    if (!stdError || !create || !dest || !defaults || !quality || !start || !writeLines || !finish || !destroy) {
        ::dlclose(lib);
        return false;
    }
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return false;
    jpeg_compress_struct cinfo{};
    jpeg_error_mgr jerr{};
    cinfo.err = stdError(&jerr);
    create(&cinfo, JPEG_LIB_VERSION, sizeof(cinfo));
    dest(&cinfo, f);
    cinfo.image_width = JDIMENSION(rgb.cols);
    cinfo.image_height = JDIMENSION(rgb.rows);
    cinfo.input_components = 4;
    cinfo.in_color_space = JCS_CMYK;
    defaults(&cinfo);  // CMYK in, CMYK stored (with the Adobe marker)
    quality(&cinfo, 95, TRUE);
    start(&cinfo, TRUE);
    std::vector<uint8_t> row(size_t(rgb.cols) * 4);
    for (int y = 0; y < rgb.rows; ++y) {
        for (int x = 0; x < rgb.cols; ++x) {
            const cv::Vec3b c = rgb.at<cv::Vec3b>(y, x);
            const uint8_t k = 255 - std::max({c[0], c[1], c[2]});
            for (int ch = 0; ch < 3; ++ch) {
                const int ink = k == 255 ? 0 : (255 - c[ch] - k) * 255 / (255 - k);
                row[size_t(x) * 4 + size_t(ch)] = uint8_t(255 - ink);  // inverted, as Adobe stores it
            }
            row[size_t(x) * 4 + 3] = uint8_t(255 - k);
        }
        JSAMPROW p = row.data();
        writeLines(&cinfo, &p, 1);
    }
    finish(&cinfo);
    destroy(&cinfo);
    std::fclose(f);
    ::dlclose(lib);
    return true;
}
#endif

TEST(CliBadInput, CmykJpeg) {
#ifndef IMPASTO_HAVE_JPEGLIB_H
    GTEST_SKIP() << "jpeglib.h is not installed: no way to make a CMYK JPEG (OpenImageIO and OpenCV write 1 or 3 "
                    "channels only); CmykTiff covers CMYK input";
#else
    fs::path dir = freshDir("fmt_cmyk_jpeg");
    cv::Mat rgb = smallPhoto();
    if (!writeCmykJpeg(dir / "in.jpg", rgb)) GTEST_SKIP() << "libjpeg.so.62 could not be loaded";
    auto in = OIIO::ImageInput::open((dir / "in.jpg").string());
    ASSERT_TRUE(in);
    EXPECT_EQ(in->spec().get_string_attribute("jpeg:ColorSpace"), "CMYK") << "not a CMYK JPEG";
    in.reset();
    // Read back as the right colours, not as their inverse.
    cv::Mat back = readImageRgb8((dir / "in.jpg").string());
    cv::Mat diff;
    cv::absdiff(back, rgb, diff);
    EXPECT_LT(cv::mean(diff)[0], 12.0);
    expectPaints(runImpasto("paint " + q(dir / "in.jpg") + " " + q(dir / "out.png") + " -q"), dir / "out.png",
                 {64, 48});
#endif
}

// CMYK the way OpenImageIO can write it: a separated TIFF.
TEST(CliBadInput, CmykTiff) {
    fs::path dir = freshDir("fmt_cmyk_tiff");
    cv::Mat rgb = smallPhoto();
    OIIO::ImageSpec spec(rgb.cols, rgb.rows, 3, OIIO::TypeDesc::UINT8);
    spec.attribute("tiff:ColorSpace", "CMYK");  // RGB given, converted to CMYK inks in the file
    writeOiio(dir / "in.tif", spec, photoFloats(rgb, 3));
    cv::Mat back = readImageRgb8((dir / "in.tif").string());
    cv::Mat diff;
    cv::absdiff(back, rgb, diff);
    EXPECT_LT(cv::mean(diff)[0], 12.0);
    expectPaints(runImpasto("paint " + q(dir / "in.tif") + " " + q(dir / "out.png") + " -q"), dir / "out.png",
                 {64, 48});
}

// ---------------------------------------------------------------------------------------------------------
// Outputs that cannot be: refused before any work, nothing written, an existing file untouched.

TEST(CliBadInput, UnwritableOutputFolder) {
    if (::geteuid() == 0) GTEST_SKIP() << "running as root, which ignores folder permissions";
    fs::path dir = freshDir("bad_unwritable");
    writePngRgb(dir / "in.png", smallPhoto());
    fs::create_directories(dir / "locked");
    fs::permissions(dir / "locked", fs::perms::owner_read | fs::perms::owner_exec);
    auto r = runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "locked" / "out.png"));
    fs::permissions(dir / "locked", fs::perms::owner_all);
    expectOneLineError(r, 1, {"out.png", "locked", "not writable"});
    expectOnly(dir / "locked", {});
}

TEST(CliBadInput, OutputFolderMissing) {
    fs::path dir = freshDir("bad_out_missing");
    writePngRgb(dir / "in.png", smallPhoto());
    expectOneLineError(runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "no" / "such" / "out.png")), 1,
                       {"out.png", "does not exist"});
    expectOnly(dir, {"in.png"});
}

TEST(CliBadInput, OutputIsAnExistingFolder) {
    fs::path dir = freshDir("bad_out_folder");
    writePngRgb(dir / "in.png", smallPhoto());
    fs::create_directories(dir / "taken.png");
    expectOneLineError(runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "taken.png")), 1,
                       {"taken.png", "folder"});
    expectOnly(dir, {"in.png", "taken.png"});
    expectOnly(dir / "taken.png", {});
}

TEST(CliBadInput, OutputEqualsInput) {
    fs::path dir = freshDir("bad_out_is_in");
    writePngRgb(dir / "same.png", smallPhoto());
    const std::string before = readFile(dir / "same.png");
    expectOneLineError(runImpasto("paint " + q(dir / "same.png") + " " + q(dir / "same.png")), 2,
                       {"same.png", "is the input"});
    EXPECT_EQ(readFile(dir / "same.png"), before);
    expectOnly(dir, {"same.png"});
}

// The same file by another spelling (./x, a hard link) is still the input.
TEST(CliBadInput, OutputEqualsInputByAnotherName) {
    fs::path dir = freshDir("bad_out_is_in_link");
    writePngRgb(dir / "same.png", smallPhoto());
    fs::create_hard_link(dir / "same.png", dir / "alias.png");
    const std::string before = readFile(dir / "same.png");
    expectOneLineError(runImpasto("paint " + q(dir / "same.png") + " " + q(dir / "alias.png")), 2,
                       {"alias.png", "is the input"});
    EXPECT_EQ(readFile(dir / "same.png"), before);
    expectOnly(dir, {"same.png", "alias.png"});
}

TEST(CliBadInput, UnknownOutputExtension) {
    fs::path dir = freshDir("bad_out_ext");
    writePngRgb(dir / "in.png", smallPhoto());
    expectOneLineError(runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "out.xyz")), 2,
                       {"out.xyz", "unknown output format"});
    expectOneLineError(runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "noext")), 2,
                       {"noext", "no extension"});
    expectOnly(dir, {"in.png"});
}

TEST(CliBadInput, UnwritableVideoFormat) {
    fs::path dir = freshDir("bad_out_video_ext");
    fs::path clip = writeTestClip(dir, 3);
    expectOneLineError(runImpasto("paint " + q(clip) + " " + q(dir / "out.flv")), 2,
                       {"out.flv", "unknown video format"});
    expectOnly(dir, {"clip.avi"});
}

TEST(CliBadInput, ClipIntoOneImage) {
    fs::path dir = freshDir("bad_clip_to_image");
    fs::path clip = writeTestClip(dir, 3);
    writeBytes(dir / "out.png", kPrecious);
    expectOneLineError(runImpasto("paint " + q(clip) + " " + q(dir / "out.png")), 2,
                       {"out.png", "clip.avi", "several frames"});
    EXPECT_EQ(readFile(dir / "out.png"), kPrecious);
    expectOnly(dir, {"clip.avi", "out.png"});
}

TEST(CliBadInput, DumpStrokesPointingAtAFile) {
    fs::path dir = freshDir("bad_dump_file");
    writePngRgb(dir / "in.png", smallPhoto());
    writeBytes(dir / "afile", kPrecious);
    expectOneLineError(runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "out.png") + " --dump-strokes " +
                                  q(dir / "afile")),
                       2, {"afile", "--dump-strokes", "not a folder"});
    EXPECT_EQ(readFile(dir / "afile"), kPrecious);
    expectOnly(dir, {"in.png", "afile"});
}

TEST(CliBadInput, TimingsIntoAMissingFolder) {
    fs::path dir = freshDir("bad_timings");
    writePngRgb(dir / "in.png", smallPhoto());
    expectOneLineError(runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "out.png") + " --timings " +
                                  q(dir / "none" / "t.json")),
                       1, {"t.json", "does not exist"});
    expectOnly(dir, {"in.png"});
}

// ---------------------------------------------------------------------------------------------------------
// Usage errors: exit 2 with the option named, before anything is read or written.

class CliUsage : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

TEST_P(CliUsage, ExitsTwoWithOneLineNamingIt) {
    fs::path dir = freshDir("usage");
    writePngRgb(dir / "in.png", smallPhoto());
    writeBytes(dir / "bad.json", "{\"seed\": ");
    writeBytes(dir / "wrong_type.json", "{\"seed\": \"seven\"}");
    writeBytes(dir / "out.png", kPrecious);
    auto [options, mention] = GetParam();
    std::string args = options;
    for (auto [from, to] : {std::pair{std::string("IN"), q(dir / "in.png")}, {"OUT", q(dir / "out.png")},
                            {"DIR", q(dir)}}) {
        for (size_t at; (at = args.find(from)) != std::string::npos;) args.replace(at, from.size(), to);
    }
    auto r = runImpasto(args);
    expectOneLineError(r, 2, {mention});
    EXPECT_EQ(readFile(dir / "out.png"), kPrecious);
    expectOnly(dir, {"in.png", "bad.json", "wrong_type.json", "out.png"});
}

INSTANTIATE_TEST_SUITE_P(
    CliBadInput, CliUsage,
    ::testing::Values(std::pair{"paint IN OUT --size 0x0", "--size '0x0'"},
                      std::pair{"paint IN OUT --size -3x4", "--size"},
                      std::pair{"paint IN OUT --size 64x-48", "--size '64x-48'"},
                      std::pair{"paint IN OUT --size bigxsmall", "--size 'bigxsmall'"},
                      std::pair{"paint IN OUT --size 99999999x2", "--size '99999999x2'"},
                      std::pair{"paint IN OUT --style cubist", "cubist"},
                      std::pair{"paint IN OUT --preset nonesuch", "nonesuch"},
                      std::pair{"paint IN OUT --config DIR/bad.json", "bad.json"},
                      std::pair{"paint IN OUT --config DIR/wrong_type.json", "wrong_type.json"},
                      std::pair{"paint IN OUT --config DIR/none.json", "none.json"},
                      std::pair{"paint IN OUT --config DIR", "is a folder"},
                      std::pair{"config --config DIR", "is a folder"},
                      std::pair{"bench IN --config DIR/wrong_type.json", "wrong_type.json"},
                      std::pair{"bench IN --config DIR/none.json", "none.json"},
                      std::pair{"config --config DIR/bad.json", "bad.json"},
                      std::pair{"paint IN OUT --frames -1", "--frames"},
                      std::pair{"paint IN OUT --frames many", "--frames"},
                      std::pair{"paint IN OUT --seed many", "--seed"},
                      std::pair{"paint IN OUT --canvas red", "red"},
                      std::pair{"paint IN OUT --coherence maybe", "maybe"},
                      std::pair{"paint IN OUT --tracker orb", "orb"},
                      std::pair{"paint IN OUT --boil -1", "--boil"},
                      std::pair{"paint IN OUT --frobnicate", "frobnicate"},
                      std::pair{"paint IN OUT extra", "extra"},
                      std::pair{"paint IN", "OUTPUT"},
                      std::pair{"paint", "INPUT"},
                      std::pair{"sculpt IN OUT", "sculpt"},
                      std::pair{"", "subcommand"}));

// --frames 0 is documented as "all frames" (`--frames N`: stop after N; 0 = all), so on a still it paints
// the one frame rather than failing.
TEST(CliBadInput, FramesZeroMeansAll) {
    fs::path dir = freshDir("frames_zero");
    writePngRgb(dir / "in.png", smallPhoto());
    expectPaints(runImpasto("paint " + q(dir / "in.png") + " " + q(dir / "out.png") + " -q --frames 0"),
                 dir / "out.png", {64, 48});
}

}  // namespace
}  // namespace impasto
