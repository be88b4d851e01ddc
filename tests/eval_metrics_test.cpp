// Image metrics (fidelity ΔE, canvas show-through) and smoke tests of the debug pictures.
#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/core.hpp>
#include <unistd.h>

#include "base/error.hpp"
#include "eval/debug_views.hpp"
#include "eval/image_metrics.hpp"
#include "io/image_io.hpp"

using namespace impasto;

namespace {

const char* kBaboon = "/usr/share/doc/opencv-doc/examples/data/baboon.jpg";

cv::Mat photoOrPattern() {
    if (std::filesystem::exists(kBaboon)) return readImageRgb8(kBaboon);
    cv::Mat m(128, 160, CV_8UC3);
    cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(256));
    return m;
}

}  // namespace

TEST(DeltaE, IdenticalImagesAreZero) {
    const cv::Mat img = photoOrPattern();
    EXPECT_DOUBLE_EQ(meanDeltaE76AfterBlur(img, img), 0.0);
}

TEST(DeltaE, KnownShiftsArePlausible) {
    const cv::Mat grey(64, 64, CV_8UC3, cv::Scalar::all(128));
    const cv::Mat lighter(64, 64, CV_8UC3, cv::Scalar::all(138));
    // sRGB 128 -> L* 53.6, 138 -> L* 57.4; a and b stay 0.
    EXPECT_NEAR(meanDeltaE76AfterBlur(grey, lighter), 3.8, 0.3);

    const cv::Mat black(32, 32, CV_8UC3, cv::Scalar::all(0)), white(32, 32, CV_8UC3, cv::Scalar::all(255));
    EXPECT_NEAR(meanDeltaE76AfterBlur(black, white), 100.0, 0.5);

    const cv::Mat photo = photoOrPattern();
    cv::Mat shifted = photo + cv::Scalar(12, 0, 0);
    const double e = meanDeltaE76AfterBlur(photo, shifted);
    EXPECT_GT(e, 1.0);
    EXPECT_LT(e, 15.0);
}

TEST(DeltaE, BlurForgivesFineTextureButNotColourChanges) {
    const cv::Mat photo = photoOrPattern();
    cv::Mat noise(photo.size(), CV_8UC3), noisy;
    cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(40));
    cv::subtract(photo + noise, cv::Scalar::all(20), noisy);  // zero-mean-ish grain
    EXPECT_LT(meanDeltaE76AfterBlur(photo, noisy, 4.0), meanDeltaE76AfterBlur(photo, noisy, 0.0));
    EXPECT_THROW(meanDeltaE76AfterBlur(photo, cv::Mat(10, 10, CV_8UC3)), Error);
}

TEST(CanvasMetrics, CountColourPixelsWithTolerance) {
    cv::Mat img(20, 20, CV_8UC3, cv::Scalar(10, 200, 10));
    for (int i = 0; i < 7; ++i) img.at<cv::Vec3b>(i, i) = {255, 0, 255};
    img.at<cv::Vec3b>(10, 3) = {250, 4, 251};
    EXPECT_EQ(countColourPixels(img, {255, 0, 255}, 0), 7u);
    EXPECT_EQ(countColourPixels(img, {255, 0, 255}, 5), 8u);
    EXPECT_EQ(countColourPixels(img, {0, 0, 0}, 0), 0u);
}

TEST(CanvasMetrics, ShowThroughIsWhereTwoCanvasesDisagree) {
    const cv::Mat photo = photoOrPattern();
    cv::Mat onMagenta = photo.clone(), onGreen = photo.clone();
    for (int i = 0; i < 25; ++i) {
        onMagenta.at<cv::Vec3b>(3, i) = {255, 0, 255};
        onGreen.at<cv::Vec3b>(3, i) = {0, 255, 0};
    }
    // Semi-transparent stroke edges tint slightly: below the tolerance they do not count.
    onGreen.at<cv::Vec3b>(8, 8)[1] = cv::saturate_cast<uint8_t>(onGreen.at<cv::Vec3b>(8, 8)[1] + 3);
    EXPECT_EQ(countCanvasShowThrough(onMagenta, onGreen, 4), 25u);
    EXPECT_EQ(countCanvasShowThrough(onMagenta, onGreen, 0), 26u);
    EXPECT_EQ(countCanvasShowThrough(photo, photo, 0), 0u);
}

TEST(CanvasMetrics, MeanAbsoluteDifference) {
    const cv::Mat a(10, 10, CV_8UC3, cv::Scalar(100, 100, 100));
    const cv::Mat b(10, 10, CV_8UC3, cv::Scalar(110, 100, 70));
    EXPECT_DOUBLE_EQ(meanAbsoluteDifference(a, a), 0.0);
    EXPECT_DOUBLE_EQ(meanAbsoluteDifference(a, b), 40.0 / 3.0);
    EXPECT_THROW(meanAbsoluteDifference(a, cv::Mat(5, 5, CV_8UC3)), Error);
}

TEST(DebugViews, DrawTheFieldTheStrokesAndTheClasses) {
    const cv::Mat photo = photoOrPattern();
    // A one-level pyramid whose tensor says "gradient along x": strokes run vertically.
    TensorPyramid pyramid;
    pyramid.imageWidth = photo.cols;
    pyramid.imageHeight = photo.rows;
    TensorLevel level;
    level.width = level.height = 1;
    level.regionPx = float(std::max(photo.cols, photo.rows));
    level.tensor = {glm::vec2(1.f, 0.f)};
    pyramid.levels.push_back(level);
    const cv::Mat field = drawTensorField(photo, pyramid, 0, 16.f);
    ASSERT_EQ(field.size(), photo.size());
    // At a grid point the segment is drawn dark; just beside it horizontally, only the faded photo.
    const cv::Vec3b onSegment = field.at<cv::Vec3b>(8 + 4, 8), beside = field.at<cv::Vec3b>(8, 8 + 5);
    EXPECT_LT(onSegment[0], 60);
    EXPECT_GT(beside[0], 100);
    EXPECT_THROW(drawTensorField(photo, pyramid, 1, 16.f), Error);

    Stroke s;
    s.id = 3;
    s.layer = 1;
    s.controlPoints = {{10.f, 10.f}, {30.f, 12.f}, {50.f, 30.f}};
    Stroke other = s;
    other.layer = 0;
    other.controlPoints = {{5.f, 60.f}, {60.f, 60.f}};
    const cv::Mat skeletons = drawStrokeSkeletons({64, 64}, {s, other}, 1);
    EXPECT_NE(skeletons.at<cv::Vec3b>(10, 10), cv::Vec3b::all(255));  // the anchor dot
    EXPECT_EQ(skeletons.at<cv::Vec3b>(60, 30), cv::Vec3b::all(255));   // other layer not drawn
    EXPECT_NE(drawStrokeSkeletons({64, 64}, {s, other}, -1).at<cv::Vec3b>(60, 30), cv::Vec3b::all(255));

    DetailMap detail;
    detail.width = 2;
    detail.height = 1;
    detail.cellPx = 32.f;
    detail.cls = {DetailClass::Textureless, DetailClass::High};
    detail.meanMagnitude = {0.f, 1.f};
    const cv::Mat grey(32, 64, CV_8UC3, cv::Scalar::all(128));
    const cv::Mat classes = drawDetailClasses(grey, detail);
    EXPECT_GT(classes.at<cv::Vec3b>(16, 10)[2], classes.at<cv::Vec3b>(16, 10)[0]);  // blue tint
    EXPECT_GT(classes.at<cv::Vec3b>(16, 50)[0], classes.at<cv::Vec3b>(16, 50)[2]);  // red tint

    const auto dir = std::filesystem::temp_directory_path() / ("impasto-debug-" + std::to_string(::getpid()));
    writeDebugPng((dir / "nested").string(), "classes", classes);
    EXPECT_EQ(readImageRgb8((dir / "nested" / "classes.png").string()).size(), classes.size());
    std::filesystem::remove_all(dir);
}
