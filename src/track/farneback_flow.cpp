#include "track/farneback_flow.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"

namespace impasto {
namespace {

// A frame's polynomial expansion f(x) ~ x'Ax + b'x + c at every pixel: b and the symmetric A.
struct Expansion {
    cv::Mat bx, by, axx, ayy, axy;  // CV_32F
};

// Farneback 2003 §4: the weighted least-squares fit on the basis {1, x, y, x^2, y^2, xy} with a Gaussian
// applicability. Its normal equations' matrix is the same at every pixel, so the fit is six separable
// correlations (the basis times the weights) followed by one fixed 6x6 solve per pixel.
void expand(const cv::Mat& image, int n, double sigma, Expansion& e) {
    const int size = 2 * n + 1;
    cv::Mat g(size, 1, CV_32F), xg(size, 1, CV_32F), xxg(size, 1, CV_32F);
    for (int k = -n; k <= n; ++k) {
        const float w = float(std::exp(-double(k * k) / (2.0 * sigma * sigma)));
        g.at<float>(k + n) = w;
        xg.at<float>(k + n) = float(k) * w;
        xxg.at<float>(k + n) = float(k * k) * w;
    }
    cv::Matx66d gram = cv::Matx66d::zeros();
    for (int y = -n; y <= n; ++y)
        for (int x = -n; x <= n; ++x) {
            const double w = double(g.at<float>(x + n)) * double(g.at<float>(y + n));
            const double basis[6] = {1.0, double(x), double(y), double(x * x), double(y * y), double(x * y)};
            for (int i = 0; i < 6; ++i)
                for (int j = 0; j < 6; ++j) gram(i, j) += w * basis[i] * basis[j];
        }
    const cv::Matx66d inverse = gram.inv(cv::DECOMP_CHOLESKY);
    // Correlations with the basis times the weights, in the basis order: (row kernel, column kernel).
    const cv::Mat* kernels[6][2] = {{&g, &g}, {&xg, &g}, {&g, &xg}, {&xxg, &g}, {&g, &xxg}, {&xg, &xg}};
    cv::Mat m[6];
    for (int i = 0; i < 6; ++i)
        cv::sepFilter2D(image, m[i], CV_32F, *kernels[i][0], *kernels[i][1], cv::Point(-1, -1), 0.0,
                        cv::BORDER_REPLICATE);
    for (cv::Mat* out : {&e.bx, &e.by, &e.axx, &e.ayy, &e.axy}) out->create(image.size(), CV_32F);
    for (int y = 0; y < image.rows; ++y) {
        const float* p[6];
        for (int i = 0; i < 6; ++i) p[i] = m[i].ptr<float>(y);
        float* bx = e.bx.ptr<float>(y);
        float* by = e.by.ptr<float>(y);
        float* axx = e.axx.ptr<float>(y);
        float* ayy = e.ayy.ptr<float>(y);
        float* axy = e.axy.ptr<float>(y);
        for (int x = 0; x < image.cols; ++x) {
            double r[6];
            for (int i = 1; i < 6; ++i) {
                r[i] = 0.0;
                for (int j = 0; j < 6; ++j) r[i] += inverse(i, j) * double(p[j][x]);
            }
            bx[x] = float(r[1]);
            by[x] = float(r[2]);
            axx[x] = float(r[3]);
            ayy[x] = float(r[4]);
            axy[x] = float(r[5] / 2.0);
        }
    }
}

// Bilinear read, clamped to the image (at least 2 x 2).
inline float bilinear(const cv::Mat& m, float x, float y) {
    x = std::min(std::max(x, 0.f), float(m.cols - 1));
    y = std::min(std::max(y, 0.f), float(m.rows - 1));
    const int ix = std::min(int(x), m.cols - 2), iy = std::min(int(y), m.rows - 2);
    const float a = x - float(ix), b = y - float(iy);
    const float* r0 = m.ptr<float>(iy) + ix;
    const float* r1 = m.ptr<float>(iy + 1) + ix;
    return (1.f - b) * ((1.f - a) * r0[0] + a * r0[1]) + b * ((1.f - a) * r1[0] + a * r1[1]);
}

// Farneback 2003 §5-7: with A the mean of the two frames' A (the second's read where the current flow d
// lands) and db = -(b2 - b1)/2 + A d, the displacement solves A d = db; averaged over the window as the
// normal equations A'A d = A'db, then solved again.
void updateFlow(const Expansion& e0, const Expansion& e1, int window, cv::Mat& u, cv::Mat& v) {
    const int w = u.cols, h = u.rows;
    cv::Mat g11(h, w, CV_32F), g12(h, w, CV_32F), g22(h, w, CV_32F), h1(h, w, CV_32F), h2(h, w, CV_32F);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float dx = u.at<float>(y, x), dy = v.at<float>(y, x);
            const float fx = float(x) + dx, fy = float(y) + dy;
            const float axx = 0.5f * (e0.axx.at<float>(y, x) + bilinear(e1.axx, fx, fy));
            const float ayy = 0.5f * (e0.ayy.at<float>(y, x) + bilinear(e1.ayy, fx, fy));
            const float axy = 0.5f * (e0.axy.at<float>(y, x) + bilinear(e1.axy, fx, fy));
            const float dbx = -0.5f * (bilinear(e1.bx, fx, fy) - e0.bx.at<float>(y, x)) + axx * dx + axy * dy;
            const float dby = -0.5f * (bilinear(e1.by, fx, fy) - e0.by.at<float>(y, x)) + axy * dx + ayy * dy;
            g11.at<float>(y, x) = axx * axx + axy * axy;
            g12.at<float>(y, x) = axy * (axx + ayy);
            g22.at<float>(y, x) = axy * axy + ayy * ayy;
            h1.at<float>(y, x) = axx * dbx + axy * dby;
            h2.at<float>(y, x) = axy * dbx + ayy * dby;
        }
    const cv::Size box(window, window);
    for (cv::Mat* m : {&g11, &g12, &g22, &h1, &h2}) cv::boxFilter(*m, *m, -1, box, cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float a = g11.at<float>(y, x), b = g12.at<float>(y, x), c = g22.at<float>(y, x);
            const float p = h1.at<float>(y, x), q = h2.at<float>(y, x);
            // A small bias keeps flat areas, whose system is near singular, from blowing up.
            const float inv = 1.f / (a * c - b * b + 1e-3f);
            u.at<float>(y, x) = (c * p - b * q) * inv;
            v.at<float>(y, x) = (a * q - b * p) * inv;
        }
}

}  // namespace

cv::Mat farnebackFlow(const cv::Mat& prevGrey, const cv::Mat& curGrey, const FarnebackParams& p) {
    if (prevGrey.type() != CV_8UC1 || curGrey.type() != CV_8UC1 || prevGrey.size() != curGrey.size() ||
        prevGrey.empty())
        throw Error("farnebackFlow: expected two non-empty CV_8U frames of one size");
    if (!(p.pyramidScale > 0.0 && p.pyramidScale < 1.0) || p.levels < 1 || p.window < 1 || p.iterations < 1 ||
        p.polyN < 1 || p.polySigma <= 0.0)
        throw Error("farnebackFlow: invalid parameters");
    cv::Mat f0, f1;
    prevGrey.convertTo(f0, CV_32F);
    curGrey.convertTo(f1, CV_32F);
    cv::Mat u, v;
    for (int k = p.levels - 1; k >= 0; --k) {
        const double scale = std::pow(p.pyramidScale, double(k));
        const cv::Size size(std::max(1, int(std::lround(prevGrey.cols * scale))),
                            std::max(1, int(std::lround(prevGrey.rows * scale))));
        if (size.width < 2 * p.polyN + 1 || size.height < 2 * p.polyN + 1) continue;
        cv::Mat i0 = f0, i1 = f1;
        if (k > 0) {
            // Blurred enough for the reduction not to alias, then reduced.
            const double sigma = (1.0 / scale - 1.0) * 0.5;
            const int ksize = std::max(3, int(std::lround(sigma * 5)) | 1);
            cv::Mat b0, b1;
            cv::GaussianBlur(f0, b0, cv::Size(ksize, ksize), sigma, sigma, cv::BORDER_REPLICATE);
            cv::GaussianBlur(f1, b1, cv::Size(ksize, ksize), sigma, sigma, cv::BORDER_REPLICATE);
            cv::resize(b0, i0, size, 0, 0, cv::INTER_LINEAR);
            cv::resize(b1, i1, size, 0, 0, cv::INTER_LINEAR);
        }
        if (u.empty()) {
            u = cv::Mat::zeros(size, CV_32F);
            v = cv::Mat::zeros(size, CV_32F);
        } else {
            const double up = double(size.width) / double(u.cols);
            cv::resize(u, u, size, 0, 0, cv::INTER_LINEAR);
            cv::resize(v, v, size, 0, 0, cv::INTER_LINEAR);
            u *= up;
            v *= up;
        }
        Expansion e0, e1;
        expand(i0, p.polyN, p.polySigma, e0);
        expand(i1, p.polyN, p.polySigma, e1);
        for (int i = 0; i < p.iterations; ++i) updateFlow(e0, e1, p.window, u, v);
    }
    if (u.empty()) return cv::Mat::zeros(prevGrey.size(), CV_32FC2);
    cv::Mat flow;
    cv::merge(std::vector<cv::Mat>{u, v}, flow);
    return flow;
}

}  // namespace impasto
