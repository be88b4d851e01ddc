#include "track/dominant_motion.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core.hpp>

namespace impasto {

DominantMotion dominantMotion(const FeatureMatches& matches, cv::Size frame, int minMatches) {
    DominantMotion result;
    const size_t n = std::min(matches.previous.size(), matches.current.size());
    if (n < size_t(std::max(3, minMatches))) return result;
    // Coordinates centred and scaled to about [-1, 1], so that the normal equations stay well conditioned.
    const double cx = 0.5 * frame.width, cy = 0.5 * frame.height;
    const double scale = 2.0 / std::max(1, std::max(frame.width, frame.height));
    std::vector<cv::Vec3d> a(n);
    std::vector<cv::Vec2d> d(n);
    for (size_t i = 0; i < n; ++i) {
        a[i] = {(matches.previous[i].x - cx) * scale, (matches.previous[i].y - cy) * scale, 1.0};
        const glm::vec2 step = matches.current[i] - matches.previous[i];
        d[i] = {double(step.x), double(step.y)};
    }
    // The displacement d = B a, by least squares over the matches marked in `keep`.
    std::vector<char> keep(n, 1);
    cv::Matx23d b;
    const auto fit = [&] {
        cv::Matx33d ata = cv::Matx33d::zeros();
        cv::Matx32d atd = cv::Matx32d::zeros();
        for (size_t i = 0; i < n; ++i) {
            if (!keep[i]) continue;
            ata += a[i] * a[i].t();
            atd += a[i] * d[i].t();
        }
        cv::Matx32d x;
        if (!cv::solve(ata, atd, x, cv::DECOMP_SVD)) return false;
        b = x.t();
        return true;
    };
    std::vector<double> residual(n);
    size_t kept = n;
    // Each round drops the matches beyond 3x the median residual (at least 0.25 px): a moving object
    // or a mismatch stops pulling on the fit of the rest.
    for (int round = 0; round < 3; ++round) {
        if (!fit()) return result;
        for (size_t i = 0; i < n; ++i) residual[i] = cv::norm(d[i] - b * a[i]);
        std::vector<double> sorted = residual;
        std::nth_element(sorted.begin(), sorted.begin() + long(n / 2), sorted.end());
        const double limit = std::max(0.25, 3.0 * sorted[n / 2]);
        kept = 0;
        for (size_t i = 0; i < n; ++i) kept += keep[i] = residual[i] <= limit;
        if (kept < size_t(minMatches) || kept < n / 2) return result;
    }
    if (!fit()) return result;
    result.inliers = kept;
    // Back to pixels: the map is p + B (scale (p - c), 1).
    result.affine = cv::Matx23f(float(1 + scale * b(0, 0)), float(scale * b(0, 1)),
                                float(b(0, 2) - scale * (b(0, 0) * cx + b(0, 1) * cy)), float(scale * b(1, 0)),
                                float(1 + scale * b(1, 1)), float(b(1, 2) - scale * (b(1, 0) * cx + b(1, 1) * cy)));
    return result;
}

}  // namespace impasto
