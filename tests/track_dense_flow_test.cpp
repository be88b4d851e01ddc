// The core's dense flows (track/dis_flow.hpp, track/farneback_flow.hpp) on real photos moved by known
// translations and rotations: the endpoint error against the truth, and against OpenCV's DISOpticalFlow
// of the same preset and calcOpticalFlowFarneback of the same parameters on the same pairs.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "base/params.hpp"
#include "track/dense_flow.hpp"
#include "support/gpu_test.hpp"

using namespace impasto;

namespace {

// Mean endpoint error of `flow` against the affine map `a` (p -> a p), over the frame less a margin
// (where the warp reflected the photo into view there is no true flow).
double endpointError(const cv::Mat& flow, const cv::Matx23d& a, int margin) {
    double sum = 0;
    long n = 0;
    for (int y = margin; y < flow.rows - margin; ++y)
        for (int x = margin; x < flow.cols - margin; ++x) {
            const cv::Vec2f f = flow.at<cv::Vec2f>(y, x);
            const double tx = a(0, 0) * x + a(0, 1) * y + a(0, 2) - x, ty = a(1, 0) * x + a(1, 1) * y + a(1, 2) - y;
            sum += std::hypot(f[0] - tx, f[1] - ty);
            ++n;
        }
    return sum / double(n);
}

cv::Mat opencvFlow(const cv::Mat& a, const cv::Mat& b, FlowMethod method) {
    cv::Mat flow;
    if (method == FlowMethod::Farneback) {
        cv::calcOpticalFlowFarneback(a, b, flow, 0.5, 3, 15, 3, 5, 1.2, 0);
        return flow;
    }
    const int preset = method == FlowMethod::DisUltrafast ? cv::DISOpticalFlow::PRESET_ULTRAFAST
                       : method == FlowMethod::DisMedium  ? cv::DISOpticalFlow::PRESET_MEDIUM
                                                          : cv::DISOpticalFlow::PRESET_FAST;
    cv::DISOpticalFlow::create(preset)->calc(a, b, flow);
    return flow;
}

struct Motion {
    const char* name;
    cv::Matx23d map;
};

std::vector<Motion> motions(cv::Size size) {
    const cv::Point2f centre(float(size.width) / 2.f, float(size.height) / 2.f);
    cv::Matx23d roll = cv::getRotationMatrix2D(centre, 2.0, 1.0);
    cv::Matx23d zoom = cv::getRotationMatrix2D(centre, -1.0, 1.02);
    zoom(0, 2) += 3.0;
    zoom(1, 2) -= 2.0;
    return {{"pan (1.3, -0.6)", cv::Matx23d(1, 0, 1.3, 0, 1, -0.6)},
            {"pan (6.5, 4.25)", cv::Matx23d(1, 0, 6.5, 0, 1, 4.25)},
            {"roll 2 deg", roll},
            {"zoom+roll+pan", zoom}};
}

const char* methodName(FlowMethod m) {
    return m == FlowMethod::DisUltrafast ? "dis-ultrafast"
           : m == FlowMethod::DisFast    ? "dis-fast"
           : m == FlowMethod::DisMedium  ? "dis-medium"
                                         : "farneback";
}

// Every preset on every motion of three photos: each pair under `bound` px of mean endpoint error and
// no worse than OpenCV's on it by more than `marginPx`, and over all pairs no worse than `ratio` times
// OpenCV's mean.
void compare(FlowMethod method, double bound, double marginPx, double ratio) {
    const cv::Size size(640, 480);
    double sumMine = 0, sumTheirs = 0;
    for (const char* photo : {"fruits.jpg", "aero3.jpg", "baboon.jpg"}) {
        const cv::Mat a = impasto::testing::greyPhoto(photo, size);
        ASSERT_FALSE(a.empty()) << photo;
        for (const Motion& m : motions(size)) {
            cv::Mat b;
            cv::warpAffine(a, b, m.map, size, cv::INTER_CUBIC, cv::BORDER_REFLECT);
            const cv::Mat flow = denseFlow(a, b, method);
            ASSERT_EQ(flow.type(), CV_32FC2);
            ASSERT_EQ(flow.size(), size);
            const double mine = endpointError(flow, m.map, 24);
            const double theirs = endpointError(opencvFlow(a, b, method), m.map, 24);
            std::printf("%-13s %-11s %-16s endpoint error %.3f px (OpenCV %.3f)\n", methodName(method), photo, m.name,
                        mine, theirs);
            EXPECT_LT(mine, bound) << photo << " " << m.name;
            EXPECT_LE(mine, theirs + marginPx) << photo << " " << m.name;
            sumMine += mine;
            sumTheirs += theirs;
        }
    }
    std::printf("%-13s mean endpoint error %.3f px (OpenCV %.3f)\n", methodName(method), sumMine / 12, sumTheirs / 12);
    EXPECT_LE(sumMine, ratio * sumTheirs);
}

TEST(DenseFlow, DisUltrafastFollowsKnownMotion) { compare(FlowMethod::DisUltrafast, 0.45, 0.1, 1.1); }
TEST(DenseFlow, DisFastFollowsKnownMotion) { compare(FlowMethod::DisFast, 0.3, 0.03, 1.05); }
TEST(DenseFlow, DisMediumFollowsKnownMotion) { compare(FlowMethod::DisMedium, 0.12, 0.03, 1.05); }
TEST(DenseFlow, FarnebackFollowsKnownMotion) { compare(FlowMethod::Farneback, 1.1, 0.12, 1.0); }

TEST(DenseFlow, StillFrameGivesZeroFlow) {
    const cv::Mat a = impasto::testing::greyPhoto("fruits.jpg", cv::Size(320, 240));
    ASSERT_FALSE(a.empty());
    for (FlowMethod m : {FlowMethod::DisUltrafast, FlowMethod::DisFast, FlowMethod::DisMedium, FlowMethod::Farneback}) {
        const double e = endpointError(denseFlow(a, a, m), cv::Matx23d(1, 0, 0, 0, 1, 0), 0);
        EXPECT_LT(e, 0.01) << methodName(m);
    }
}

}  // namespace
