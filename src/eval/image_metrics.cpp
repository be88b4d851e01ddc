#include "eval/image_metrics.hpp"

#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"

namespace impasto {

namespace {

void requireRgb8(const cv::Mat& m, const char* what) {
    if (m.empty() || m.type() != CV_8UC3)
        throw Error(std::string(what) + ": expected a non-empty 8-bit RGB image (CV_8UC3)");
}

void requireSameSize(const cv::Mat& a, const cv::Mat& b, const char* what) {
    if (a.size() != b.size())
        throw Error(std::string(what) + ": image sizes differ (" + std::to_string(a.cols) + "x" +
                    std::to_string(a.rows) + " vs " + std::to_string(b.cols) + "x" + std::to_string(b.rows) + ")");
}

cv::Mat blurredLab(const cv::Mat& rgb8, double sigma) {
    cv::Mat f;
    rgb8.convertTo(f, CV_32FC3, 1.0 / 255.0);
    if (sigma > 0.0) cv::GaussianBlur(f, f, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
    cv::Mat lab;
    // Float input in [0,1] keeps Lab unquantised (L in [0,100]); RGB2Lab undoes the sRGB curve itself.
    cv::cvtColor(f, lab, cv::COLOR_RGB2Lab);
    return lab;
}

}  // namespace

double meanDeltaE76AfterBlur(const cv::Mat& aRgb8, const cv::Mat& bRgb8, double sigma) {
    requireRgb8(aRgb8, "meanDeltaE76AfterBlur");
    requireRgb8(bRgb8, "meanDeltaE76AfterBlur");
    requireSameSize(aRgb8, bRgb8, "meanDeltaE76AfterBlur");
    const cv::Mat la = blurredLab(aRgb8, sigma), lb = blurredLab(bRgb8, sigma);
    double sum = 0.0;
    for (int y = 0; y < la.rows; ++y) {
        const auto* pa = la.ptr<cv::Vec3f>(y);
        const auto* pb = lb.ptr<cv::Vec3f>(y);
        for (int x = 0; x < la.cols; ++x) sum += cv::norm(pa[x] - pb[x]);
    }
    return sum / double(la.total());
}

size_t countColourPixels(const cv::Mat& rgb8, cv::Vec3b colour, int tolerance) {
    requireRgb8(rgb8, "countColourPixels");
    const cv::Scalar lo(colour[0] - tolerance, colour[1] - tolerance, colour[2] - tolerance);
    const cv::Scalar hi(colour[0] + tolerance, colour[1] + tolerance, colour[2] + tolerance);
    cv::Mat mask;
    cv::inRange(rgb8, lo, hi, mask);
    return size_t(cv::countNonZero(mask));
}

size_t countCanvasShowThrough(const cv::Mat& paintedOnCanvasA, const cv::Mat& paintedOnCanvasB, int tolerance) {
    requireRgb8(paintedOnCanvasA, "countCanvasShowThrough");
    requireRgb8(paintedOnCanvasB, "countCanvasShowThrough");
    requireSameSize(paintedOnCanvasA, paintedOnCanvasB, "countCanvasShowThrough");
    cv::Mat diff;
    cv::absdiff(paintedOnCanvasA, paintedOnCanvasB, diff);
    // Largest channel difference per pixel, then a threshold.
    cv::Mat channels[3];
    cv::split(diff, channels);
    cv::Mat maxDiff = cv::max(cv::max(channels[0], channels[1]), channels[2]);
    return size_t(cv::countNonZero(maxDiff > tolerance));
}

double meanAbsoluteDifference(const cv::Mat& a, const cv::Mat& b) {
    if (a.empty() || a.type() != b.type() || a.depth() != CV_8U)
        throw Error("meanAbsoluteDifference: expected two non-empty 8-bit images of the same type");
    requireSameSize(a, b, "meanAbsoluteDifference");
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    const cv::Scalar perChannel = cv::mean(diff);
    double sum = 0.0;
    for (int c = 0; c < a.channels(); ++c) sum += perChannel[c];
    return sum / a.channels();
}

}  // namespace impasto
