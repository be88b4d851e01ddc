#include "track/dense_flow.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "track/dis_flow.hpp"
#include "track/dominant_motion.hpp"
#include "track/farneback_flow.hpp"

namespace impasto {

cv::Mat flowGrey(const cv::Mat& rgb8) {
    if (rgb8.empty() || rgb8.depth() != CV_8U) throw Error("flowGrey: expected an 8-bit frame");
    cv::Mat grey;
    if (rgb8.channels() == 1) return rgb8;
    cv::cvtColor(rgb8, grey, rgb8.channels() == 4 ? cv::COLOR_RGBA2GRAY : cv::COLOR_RGB2GRAY);
    return grey;
}

cv::Mat denseFlow(const cv::Mat& prevGrey, const cv::Mat& curGrey, FlowMethod method) {
    if (prevGrey.type() != CV_8U || curGrey.type() != CV_8U || prevGrey.size() != curGrey.size())
        throw Error("denseFlow: expected two CV_8U frames of one size");
    switch (method) {
        case FlowMethod::DisUltrafast: return disFlow(prevGrey, curGrey, disUltrafast());
        case FlowMethod::DisMedium: return disFlow(prevGrey, curGrey, disMedium());
        case FlowMethod::Farneback: return farnebackFlow(prevGrey, curGrey, FarnebackParams{});
        case FlowMethod::DisFast: break;
    }
    return disFlow(prevGrey, curGrey, disFast());
}

double noiseSigma(const cv::Mat& grey8, cv::Mat& response) {
    if (grey8.type() != CV_8U || grey8.rows < 3 || grey8.cols < 3) throw Error("noiseSigma: expected a CV_8U frame");
    // The mask cancels planes and so smooth content; on Gaussian noise its response has 6 sigma of
    // spread (the root of the squared weights' sum, 36). Its median absolute value, 0.6745 of that,
    // ignores the edges and fine texture that bias a mean.
    const cv::Matx33f mask(1, -2, 1, -2, 4, -2, 1, -2, 1);
    cv::filter2D(grey8, response, CV_16S, mask);
    constexpr int kMax = 16 * 255;
    std::vector<int> histogram(kMax + 1, 0);
    for (int y = 1; y < grey8.rows - 1; ++y) {
        const int16_t* r = response.ptr<int16_t>(y);
        for (int x = 1; x < grey8.cols - 1; ++x) ++histogram[size_t(std::min(kMax, std::abs(int(r[x]))))];
    }
    const long half = long(grey8.rows - 2) * long(grey8.cols - 2) / 2;
    long seen = 0;
    int median = 0;
    while (median < kMax && (seen += histogram[size_t(median)]) <= half) ++median;
    return double(median) / (0.6745 * 6.0);
}

void measureFlowTexture(const cv::Mat& grey8, FlowTextureBuffers& b) {
    if (grey8.type() != CV_8U) throw Error("measureFlowTexture: expected a CV_8U frame");
    cv::Sobel(grey8, b.gx, CV_16S, 1, 0, 3);
    cv::Sobel(grey8, b.gy, CV_16S, 0, 1, 3);
    cv::multiply(b.gx, b.gx, b.xx, 1.0, CV_32F);
    cv::multiply(b.gy, b.gy, b.yy, 1.0, CV_32F);
    cv::multiply(b.gx, b.gy, b.xy, 1.0, CV_32F);
    const cv::Size window(9, 9);
    cv::boxFilter(b.xx, b.xx, -1, window);
    cv::boxFilter(b.yy, b.yy, -1, window);
    cv::boxFilter(b.xy, b.xy, -1, window);
}

void keepMeasurableFlow(cv::Mat& flow, const FlowTextureBuffers& b, double sigma, const cv::Matx23f& shared,
                        double textureToNoise) {
    if (textureToNoise <= 0.0) return;
    if (flow.type() != CV_32FC2 || b.xx.type() != CV_32F || flow.size() != b.xx.size())
        throw Error("keepMeasurableFlow: expected a CV_32FC2 flow and the texture of a frame of its size");
    const float needed = float(textureToNoise * 12.0 * sigma * sigma);
    // Each pixel on its own: rows over OpenCV's threads.
    cv::parallel_for_(cv::Range(0, flow.rows), [&](const cv::Range& rows) {
        for (int y = rows.start; y < rows.end; ++y) {
            const float* xx = b.xx.ptr<float>(y);
            const float* yy = b.yy.ptr<float>(y);
            const float* xy = b.xy.ptr<float>(y);
            cv::Vec2f* f = flow.ptr<cv::Vec2f>(y);
            for (int x = 0; x < flow.cols; ++x) {
                // The eigenvalues are mean -+ root; compared without the root where they can be.
                const float half = 0.5f * (xx[x] - yy[x]), mean = 0.5f * (xx[x] + yy[x]);
                const float root2 = half * half + xy[x] * xy[x], above = mean - needed;
                if (above >= 0.f && above * above >= root2) continue;  // the smaller counts: all of it is measured
                const glm::vec2 step = mapPoint(shared, glm::vec2(float(x), float(y))) - glm::vec2(float(x), float(y));
                const cv::Vec2f common{step.x, step.y};
                if (above < 0.f && above * above > root2) {  // neither counts: a flat area
                    f[x] = common;
                    continue;
                }
                // An edge: only the flow across it (along the gradient, the major eigenvector) is measured.
                const float larger = mean + std::sqrt(root2);
                cv::Vec2f across = half >= 0.f ? cv::Vec2f(larger - yy[x], xy[x]) : cv::Vec2f(xy[x], larger - xx[x]);
                across *= 1.f / std::max(1e-20f, std::sqrt(across.dot(across)));
                f[x] = common + across * (f[x] - common).dot(across);
            }
        }
    });
}

}  // namespace impasto
