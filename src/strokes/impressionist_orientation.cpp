#include "strokes/impressionist_orientation.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "strokes/impressionist_sampling.hpp"
#include "strokes/parallel_tasks.hpp"

namespace impasto {

namespace {

constexpr float kDegToRad = float(M_PI / 180.0);

// Doubled angle of the stroke direction from a gradient: the stroke is the gradient turned by 90°,
// which flips the doubled angle: (cos 2φ, sin 2φ) = -(gx² - gy², 2 gx gy) / |g|².
cv::Vec2f doubledFromGradient(cv::Vec2f g) {
    const float m2 = g[0] * g[0] + g[1] * g[1];
    if (m2 <= 0.f) return {0.f, 0.f};
    return {-(g[0] * g[0] - g[1] * g[1]) / m2, -2.f * g[0] * g[1] / m2};
}

cv::Vec2f doubledFromDirection(cv::Vec2f d) { return {d[0] * d[0] - d[1] * d[1], 2.f * d[0] * d[1]}; }

cv::Vec2f directionFromDoubled(cv::Vec2f v, cv::Vec2f fallback) {
    if (v[0] * v[0] + v[1] * v[1] < 1e-12f) return fallback;
    const float phi = 0.5f * std::atan2(v[1], v[0]);
    return {std::cos(phi), std::sin(phi)};
}

cv::Vec2f directionOfAngle(float deg) { return {std::cos(deg * kDegToRad), std::sin(deg * kDegToRad)}; }

void checkInputs(const cv::Mat& gradient, const cv::Mat& nearZero) {
    if (gradient.type() != CV_32FC2) throw Error("gradient fill: expected a CV_32FC2 gradient");
    if (nearZero.type() != CV_8U || nearZero.size() != gradient.size())
        throw Error("gradient fill: expected a CV_8U near-zero mask of the gradient's size");
}

// Thin-plate radial basis r² log r, written with r² so no square root is needed.
double tpsKernel(double r2) { return r2 > 1e-20 ? 0.5 * r2 * std::log(r2) : 0.0; }

}  // namespace

float orientationBlurSigma(const ImpressionistParams& p) {
    return p.clipBlurSigma + p.orientationExtraRadiusPx / (2.f * std::sqrt(3.f));
}

cv::Mat orientationGradient(const cv::Mat& intensity, const ImpressionistParams& p) {
    if (intensity.type() != CV_32F) throw Error("orientationGradient: expected a CV_32F intensity image");
    const float sigma = orientationBlurSigma(p);
    // A fresh output: blurring into a header that shares the caller's intensity would overwrite it.
    cv::Mat blurred;
    if (sigma > 0.f)
        cv::GaussianBlur(intensity, blurred, cv::Size(0, 0), sigma, sigma, cv::BORDER_REPLICATE);
    else
        blurred = intensity;
    cv::Mat g[2], gradient;
    cv::Sobel(blurred, g[0], CV_32F, 1, 0, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
    cv::Sobel(blurred, g[1], CV_32F, 0, 1, 3, 1.0, 0.0, cv::BORDER_REPLICATE);
    cv::merge(g, 2, gradient);
    return gradient;
}

float gradientNoiseGain(const ImpressionistParams& p) {
    // The Gaussian sampled out to 3 sigma (as the GPU blur samples it), convolved with each of the Sobel's separable factors:
    // the 2-D kernel is their outer product, so its sum of squares is the product of theirs.
    const double sigma = orientationBlurSigma(p);
    const int radius = sigma > 0.0 ? int(std::ceil(3.0 * sigma)) : 0;
    std::vector<double> g(size_t(2 * radius + 1));
    double sum = 0.0;
    for (int i = -radius; i <= radius; ++i) sum += g[size_t(i + radius)] = sigma > 0.0 ? std::exp(-i * i / (2.0 * sigma * sigma)) : 1.0;
    const auto squaredNorm = [&](const double (&factor)[3]) {
        std::vector<double> k(g.size() + 2, 0.0);
        for (size_t i = 0; i < g.size(); ++i)
            for (size_t j = 0; j < 3; ++j) k[i + j] += g[i] / sum * factor[j];
        double q = 0.0;
        for (double v : k) q += v * v;
        return q;
    };
    return float(std::sqrt(squaredNorm({-1.0, 0.0, 1.0}) * squaredNorm({1.0, 2.0, 1.0})));
}

float nearZeroThreshold(const ImpressionistParams& p, double noiseSigma) {
    if (noiseSigma <= 0.0 || p.directionToNoise <= 0.f) return p.nearZeroGradient;
    return std::max(p.nearZeroGradient, p.directionToNoise * gradientNoiseGain(p) * float(noiseSigma));
}

cv::Mat nearZeroGradientMask(const cv::Mat& gradient, float threshold) {
    if (gradient.type() != CV_32FC2) throw Error("nearZeroGradientMask: expected a CV_32FC2 gradient");
    cv::Mat mask(gradient.size(), CV_8U);
    for (int y = 0; y < gradient.rows; ++y) {
        const cv::Vec2f* g = gradient.ptr<cv::Vec2f>(y);
        uint8_t* m = mask.ptr<uint8_t>(y);
        for (int x = 0; x < gradient.cols; ++x)
            m[x] = std::abs(g[x][0]) < threshold && std::abs(g[x][1]) < threshold ? 255 : 0;
    }
    return mask;
}

cv::Mat strokeDirections(const cv::Mat& gradient) {
    if (gradient.type() != CV_32FC2) throw Error("strokeDirections: expected a CV_32FC2 gradient");
    cv::Mat out(gradient.size(), CV_32FC2);
    for (int y = 0; y < gradient.rows; ++y) {
        const cv::Vec2f* g = gradient.ptr<cv::Vec2f>(y);
        cv::Vec2f* o = out.ptr<cv::Vec2f>(y);
        for (int x = 0; x < gradient.cols; ++x) {
            const float m = std::hypot(g[x][0], g[x][1]);
            // §3.B: 90° added to the gradient angle.
            o[x] = m > 0.f ? cv::Vec2f(-g[x][1] / m, g[x][0] / m) : cv::Vec2f(0.f, 0.f);
        }
    }
    return out;
}

cv::Mat fillThinPlate(const cv::Mat& gradient, const cv::Mat& nearZero, int maxPoints, float fallbackAngleDeg,
                      int evalStepPx, int reachPx) {
    checkInputs(gradient, nearZero);
    cv::Mat out = strokeDirections(gradient);
    const int w = gradient.cols, h = gradient.rows;
    if (cv::countNonZero(nearZero) == 0) return out;
    const cv::Vec2f fallback = directionOfAngle(fallbackAngleDeg);

    // The good pixels that can matter: those near a near-zero one (the rest only cost spline centres).
    cv::Mat nearBad;
    cv::dilate(nearZero, nearBad, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * reachPx + 1, 2 * reachPx + 1)));
    struct Candidate { int x, y; float strength; };
    std::vector<Candidate> candidates;
    for (int y = 0; y < h; ++y) {
        const cv::Vec2f* g = gradient.ptr<cv::Vec2f>(y);
        const uint8_t* bad = nearZero.ptr<uint8_t>(y);
        const uint8_t* near = nearBad.ptr<uint8_t>(y);
        for (int x = 0; x < w; ++x)
            if (!bad[x] && near[x]) candidates.push_back({x, y, g[x][0] * g[x][0] + g[x][1] * g[x][1]});
    }
    if (candidates.empty()) {
        out.setTo(cv::Scalar(fallback[0], fallback[1]));
        return out;
    }
    // Thin to at most maxPoints: the coarsest grid step that keeps enough cells, strongest per cell.
    std::vector<Candidate> centres;
    for (int cell = 1;; cell = cell + std::max(1, cell / 2)) {
        const int cw = (w + cell - 1) / cell, ch = (h + cell - 1) / cell;
        std::vector<int> best(size_t(cw) * size_t(ch), -1);
        for (int i = 0; i < int(candidates.size()); ++i) {
            int& b = best[size_t(candidates[size_t(i)].y / cell) * size_t(cw) + size_t(candidates[size_t(i)].x / cell)];
            if (b < 0 || candidates[size_t(i)].strength > candidates[size_t(b)].strength) b = i;
        }
        centres.clear();
        for (int b : best)
            if (b >= 0) centres.push_back(candidates[size_t(b)]);
        if (int(centres.size()) <= maxPoints) break;
    }

    // Solve [K + λI, P; Pᵀ, 0] [weights; affine] = [values; 0] for both doubled-angle components, in
    // coordinates scaled to about [0, 1] for conditioning; the small λ smooths noisy neighbours.
    const int n = int(centres.size());
    const double scale = 1.0 / double(std::max(w, h));
    cv::Mat A = cv::Mat::zeros(n + 3, n + 3, CV_64F), b = cv::Mat::zeros(n + 3, 2, CV_64F);
    std::vector<double> cx(static_cast<size_t>(n)), cy(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
        cx[size_t(i)] = (centres[size_t(i)].x + 0.5) * scale;
        cy[size_t(i)] = (centres[size_t(i)].y + 0.5) * scale;
        const cv::Vec2f v = doubledFromGradient(gradient.at<cv::Vec2f>(centres[size_t(i)].y, centres[size_t(i)].x));
        b.at<double>(i, 0) = v[0];
        b.at<double>(i, 1) = v[1];
    }
    const double lambda = 1e-4;
    for (int i = 0; i < n; ++i) {
        double* row = A.ptr<double>(i);
        for (int j = 0; j < n; ++j) {
            const double dx = cx[size_t(i)] - cx[size_t(j)], dy = cy[size_t(i)] - cy[size_t(j)];
            row[j] = tpsKernel(dx * dx + dy * dy);
        }
        row[i] += lambda;
        row[n] = 1.0, row[n + 1] = cx[size_t(i)], row[n + 2] = cy[size_t(i)];
        A.at<double>(n, i) = 1.0, A.at<double>(n + 1, i) = cx[size_t(i)], A.at<double>(n + 2, i) = cy[size_t(i)];
    }
    cv::Mat coeffs;
    if (n < 3 || !cv::solve(A, b, coeffs, cv::DECOMP_LU)) {
        // Too few or collinear centres: the mean orientation of what there is.
        cv::Vec2f mean{0.f, 0.f};
        for (int i = 0; i < n; ++i) mean += cv::Vec2f(float(b.at<double>(i, 0)), float(b.at<double>(i, 1)));
        const cv::Vec2f d = directionFromDoubled(mean, fallback);
        out.setTo(cv::Scalar(d[0], d[1]), nearZero);
        return out;
    }

    // Evaluate on the nodes of a coarse grid that touch a near-zero pixel, then interpolate.
    const int step = std::max(1, evalStepPx);
    const int gw = (w - 1) / step + 2, gh = (h - 1) / step + 2;
    cv::Mat needed = cv::Mat::zeros(gh, gw, CV_8U);
    for (int y = 0; y < h; ++y) {
        const uint8_t* bad = nearZero.ptr<uint8_t>(y);
        for (int x = 0; x < w; ++x)
            if (bad[x]) {
                const int gx = x / step, gy = y / step;
                needed.at<uint8_t>(gy, gx) = needed.at<uint8_t>(gy, gx + 1) = 1;
                needed.at<uint8_t>(gy + 1, gx) = needed.at<uint8_t>(gy + 1, gx + 1) = 1;
            }
    }
    cv::Mat nodes(gh, gw, CV_32FC2, cv::Scalar(0, 0));
    const double* wts = coeffs.ptr<double>(0);
    for (int gy = 0; gy < gh; ++gy)
        for (int gx = 0; gx < gw; ++gx) {
            if (!needed.at<uint8_t>(gy, gx)) continue;
            const double px = (gx * step + 0.5) * scale, py = (gy * step + 0.5) * scale;
            double v0 = wts[2 * n] + wts[2 * (n + 1)] * px + wts[2 * (n + 2)] * py;
            double v1 = wts[2 * n + 1] + wts[2 * (n + 1) + 1] * px + wts[2 * (n + 2) + 1] * py;
            for (int i = 0; i < n; ++i) {
                const double dx = px - cx[size_t(i)], dy = py - cy[size_t(i)];
                const double k = tpsKernel(dx * dx + dy * dy);
                v0 += wts[2 * i] * k;
                v1 += wts[2 * i + 1] * k;
            }
            nodes.at<cv::Vec2f>(gy, gx) = cv::Vec2f(float(v0), float(v1));
        }
    for (int y = 0; y < h; ++y) {
        const uint8_t* bad = nearZero.ptr<uint8_t>(y);
        cv::Vec2f* o = out.ptr<cv::Vec2f>(y);
        const int gy = y / step;
        const float ay = float(y - gy * step) / float(step);
        for (int x = 0; x < w; ++x) {
            if (!bad[x]) continue;
            const int gx = x / step;
            const float ax = float(x - gx * step) / float(step);
            const cv::Vec2f v = (nodes.at<cv::Vec2f>(gy, gx) * (1.f - ax) + nodes.at<cv::Vec2f>(gy, gx + 1) * ax) * (1.f - ay) +
                                (nodes.at<cv::Vec2f>(gy + 1, gx) * (1.f - ax) + nodes.at<cv::Vec2f>(gy + 1, gx + 1) * ax) * ay;
            o[x] = directionFromDoubled(v, fallback);
        }
    }
    return out;
}

cv::Mat fillPullPush(const cv::Mat& gradient, const cv::Mat& nearZero, float fallbackAngleDeg) {
    checkInputs(gradient, nearZero);
    cv::Mat out = strokeDirections(gradient);
    if (cv::countNonZero(nearZero) == 0) return out;
    const cv::Vec2f fallback = directionOfAngle(fallbackAngleDeg);

    // Level 0: doubled angles premultiplied by their weight (x, y) and the weight (z).
    std::vector<cv::Mat> levels(1, cv::Mat(gradient.size(), CV_32FC3));
    for (int y = 0; y < gradient.rows; ++y) {
        const cv::Vec2f* g = gradient.ptr<cv::Vec2f>(y);
        const uint8_t* bad = nearZero.ptr<uint8_t>(y);
        cv::Vec3f* l = levels[0].ptr<cv::Vec3f>(y);
        for (int x = 0; x < gradient.cols; ++x) {
            const cv::Vec2f v = bad[x] ? cv::Vec2f(0.f, 0.f) : doubledFromGradient(g[x]);
            l[x] = bad[x] ? cv::Vec3f(0.f, 0.f, 0.f) : cv::Vec3f(v[0], v[1], 1.f);
        }
    }
    // Pull: 2x2 sums, weights capped at 1 so one good pixel fully defines its coarse cell.
    while (levels.back().cols > 1 || levels.back().rows > 1) {
        const cv::Mat& fine = levels.back();
        cv::Mat coarse((fine.rows + 1) / 2, (fine.cols + 1) / 2, CV_32FC3);
        for (int y = 0; y < coarse.rows; ++y)
            for (int x = 0; x < coarse.cols; ++x) {
                cv::Vec3f s(0.f, 0.f, 0.f);
                for (int dy = 0; dy < 2; ++dy)
                    for (int dx = 0; dx < 2; ++dx)
                        if (2 * y + dy < fine.rows && 2 * x + dx < fine.cols) s += fine.at<cv::Vec3f>(2 * y + dy, 2 * x + dx);
                if (s[2] > 1.f) s *= 1.f / s[2];
                coarse.at<cv::Vec3f>(y, x) = s;
            }
        levels.push_back(coarse);
    }
    // Push: what a cell lacks in weight comes from its parent (interpolated bilinearly, so no blocks).
    for (int k = int(levels.size()) - 2; k >= 0; --k) {
        cv::Mat& fine = levels[size_t(k)];
        const cv::Mat& coarse = levels[size_t(k + 1)];
        for (int y = 0; y < fine.rows; ++y)
            for (int x = 0; x < fine.cols; ++x) {
                cv::Vec3f& f = fine.at<cv::Vec3f>(y, x);
                if (f[2] >= 1.f) continue;
                const cv::Vec3f c = sampleBilinear<cv::Vec3f>(coarse, glm::vec2((x + 0.5f) * 0.5f, (y + 0.5f) * 0.5f));
                const cv::Vec3f cn = c[2] > 0.f ? c * (1.f / c[2]) : cv::Vec3f(0.f, 0.f, 0.f);
                f = f + cn * (1.f - f[2]);
            }
    }
    for (int y = 0; y < out.rows; ++y) {
        const uint8_t* bad = nearZero.ptr<uint8_t>(y);
        const cv::Vec3f* l = levels[0].ptr<cv::Vec3f>(y);
        cv::Vec2f* o = out.ptr<cv::Vec2f>(y);
        for (int x = 0; x < out.cols; ++x)
            if (bad[x]) o[x] = directionFromDoubled(cv::Vec2f(l[x][0], l[x][1]), fallback);
    }
    return out;
}

cv::Mat orientationField(const cv::Mat& intensity, const ImpressionistParams& p, GradientFill fill,
                         const GradientFillHook& pullPush, double noiseSigma) {
    const cv::Mat gradient = orientationGradient(intensity, p);
    const cv::Mat nearZero = nearZeroGradientMask(gradient, nearZeroThreshold(p, noiseSigma));
    if (fill == GradientFill::ThinPlate) return fillThinPlate(gradient, nearZero, p.thinPlatePoints, p.angleDeg);
    if (pullPush) return pullPush(gradient, nearZero);
    return fillPullPush(gradient, nearZero, p.angleDeg);
}

namespace {

// The direction field at px, bilinear in doubled-angle form (d and -d are the same stroke and must not
// cancel): a doubled-angle vector, not normalised.
glm::vec2 sampleDoubled(const cv::Mat& directions, glm::vec2 px) {
    const float fx = std::clamp(px.x - 0.5f, 0.f, float(directions.cols - 1));
    const float fy = std::clamp(px.y - 0.5f, 0.f, float(directions.rows - 1));
    const int x0 = int(fx), y0 = int(fy);
    const int x1 = std::min(x0 + 1, directions.cols - 1), y1 = std::min(y0 + 1, directions.rows - 1);
    const float ax = fx - float(x0), ay = fy - float(y0);
    const auto at = [&](int x, int y) { return doubledFromDirection(directions.at<cv::Vec2f>(y, x)); };
    const cv::Vec2f v = (at(x0, y0) * (1.f - ax) + at(x1, y0) * ax) * (1.f - ay) + (at(x0, y1) * (1.f - ax) + at(x1, y1) * ax) * ay;
    return {v[0], v[1]};
}

// The stroke's direction from the doubled-angle field sample(centre), through the running heading (its
// half angle, halfAngleDirection), turned by the stroke's own perturbation; prefetch(centre) starts the
// reads of a sample to come.
template <class Prefetch, class Sample>
void orientFollowing(std::span<ImpressionistStroke> strokes, Following following, const Prefetch& prefetch,
                     const Sample& sample) {
    // Axial directions blend as doubled-angle vectors: a and a + pi are the same stroke.
    const float minCos = std::cos(2.f * following.follow);
    const auto ahead = [&](const ImpressionistStroke& s) { prefetch(s.centre); };
    forEachItem(strokes, kStrokesPerTask, ahead, [&](ImpressionistStroke& s) {
        const glm::vec2 sampled = sample(s.centre);
        const float len = glm::length(s.heading);
        const bool small = len > 0.f && glm::dot(s.heading / len, sampled) >= minCos;
        s.heading = small ? s.heading + (sampled - s.heading) * following.weight : sampled;
        const glm::vec2 d = halfAngleDirection(s.heading), t = s.dTurn;
        s.direction = {d.x * t.x - d.y * t.y, d.y * t.x + d.x * t.y};
    });
}

}  // namespace

float sampleStrokeAngle(const cv::Mat& directions, glm::vec2 px) {
    const glm::vec2 v = sampleDoubled(directions, px);
    return 0.5f * std::atan2(v.y, v.x);
}

void orientStrokes(std::span<ImpressionistStroke> strokes, const cv::Mat& directions, const ImpressionistParams& p,
                   Following following) {
    if (p.constantAngle) {
        for (auto& s : strokes) setAngle(s, p.angleDeg * kDegToRad + s.dAngle);
        return;
    }
    if (directions.type() != CV_32FC2) throw Error("orientStrokes: expected a CV_32FC2 direction field");
    const BilinearReader<cv::Vec2f> texels(directions);
    const auto prefetch = [&](glm::vec2 c) { texels.prefetch(c); };
    orientFollowing(strokes, following, prefetch, [&](glm::vec2 c) {
        const glm::vec2 v = sampleDoubled(directions, c);
        const float r2 = glm::dot(v, v);
        return r2 > 0.f ? v / std::sqrt(r2) : glm::vec2(1.f, 0.f);
    });
}

glm::vec2 doubledStrokeAt(const TensorPyramid& field, glm::vec2 px) {
    const glm::vec2 t = field.tensorAt(0, px);
    const float r2 = glm::dot(t, t);
    return r2 < 1e-20f ? glm::vec2(1.f, 0.f) : -t / std::sqrt(r2);
}

void orientStrokes(std::span<ImpressionistStroke> strokes, const TensorPyramid& field, const ImpressionistParams& p,
                   Following following) {
    if (p.constantAngle) {
        for (auto& s : strokes) setAngle(s, p.angleDeg * kDegToRad + s.dAngle);
        return;
    }
    if (field.levels.empty()) throw Error("orientStrokes: an empty tensor pyramid");
    const TensorLevel& finest = field.level(0);
    orientFollowing(strokes, following, [&](glm::vec2 c) { finest.prefetch(c); },
                    [&](glm::vec2 c) { return doubledStrokeAt(field, c); });
}

}  // namespace impasto
