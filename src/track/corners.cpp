#include "track/corners.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "impasto/error.hpp"

namespace impasto {
namespace {

// The Harris window and its derivative aperture reach 2 px; responses closer to the border are
// shaped by the reflected padding rather than by the image, so no corner is taken there.
constexpr int kBorderPx = 4;
// Half-size of the cornerSubPix window; kept below the spacing so neighbours do not pull each other.
constexpr int kSubpixelHalfWindow = 3;

struct Candidate {
    float strength;
    int x, y;
};

// Greedy strongest-first selection with a minimum spacing. Grid buckets of side minSpacing mean a
// conflicting corner can only sit in the 3x3 buckets around a candidate: O(1) per test.
std::vector<Candidate> spacedStrongest(std::vector<Candidate> candidates, int width, int height,
                                       const CornerParams& p) {
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
        if (a.strength != b.strength) return a.strength > b.strength;
        return a.y != b.y ? a.y < b.y : a.x < b.x;  // deterministic order among equal responses
    });
    std::vector<Candidate> kept;
    const size_t limit = size_t(std::max(0, p.maxCorners));
    if (p.minSpacingPx <= 1.f) {
        candidates.resize(std::min(candidates.size(), limit));
        return candidates;
    }
    const float cell = p.minSpacingPx;
    const int gw = int(std::ceil(float(width) / cell)), gh = int(std::ceil(float(height) / cell));
    std::vector<std::vector<int>> buckets(size_t(gw) * size_t(gh));
    const float minSq = p.minSpacingPx * p.minSpacingPx;
    for (const Candidate& c : candidates) {
        if (kept.size() >= limit) break;
        const int bx = std::min(gw - 1, int(float(c.x) / cell)), by = std::min(gh - 1, int(float(c.y) / cell));
        bool clear = true;
        for (int y = std::max(0, by - 1); clear && y <= std::min(gh - 1, by + 1); ++y)
            for (int x = std::max(0, bx - 1); clear && x <= std::min(gw - 1, bx + 1); ++x)
                for (int i : buckets[size_t(y) * size_t(gw) + size_t(x)]) {
                    const float dx = float(kept[size_t(i)].x - c.x), dy = float(kept[size_t(i)].y - c.y);
                    if (dx * dx + dy * dy < minSq) {
                        clear = false;
                        break;
                    }
                }
        if (!clear) continue;
        buckets[size_t(by) * size_t(gw) + size_t(bx)].push_back(int(kept.size()));
        kept.push_back(c);
    }
    return kept;
}

}  // namespace

Corners detectHarrisCorners(const cv::Mat& grey8, const CornerParams& params) {
    if (grey8.empty() || grey8.type() != CV_8UC1) throw Error("corners: the frame must be a non-empty 8-bit grey image");
    Corners out;
    if (grey8.cols <= 2 * kBorderPx || grey8.rows <= 2 * kBorderPx || params.maxCorners <= 0) return out;

    cv::Mat response;
    cv::cornerHarris(grey8, response, kHarrisBlockSize, kHarrisApertureSize, kHarrisK, cv::BORDER_REFLECT_101);
    // Strength = sqrt(R) where R > 0 (see corners.hpp); edges and flat areas (R <= 0) get 0. The square
    // root and max(., 0) are monotone, so the strongest strength, the 3x3 maxima and the threshold test
    // are decided on R itself: the root is taken only for the few pixels near the threshold, with the
    // very comparisons a strength image would make.
    const auto strengthOf = [](float r) { return std::sqrt(std::max(r, 0.f)); };
    const cv::Rect inner(kBorderPx, kBorderPx, grey8.cols - 2 * kBorderPx, grey8.rows - 2 * kBorderPx);
    float maxResponse = 0.f;
    for (int y = inner.y; y < inner.y + inner.height; ++y) {
        const float* r = response.ptr<float>(y);
        float rowMax = 0.f;
        for (int x = inner.x; x < inner.x + inner.width; ++x) rowMax = std::max(rowMax, r[x]);
        maxResponse = std::max(maxResponse, rowMax);
    }
    const float maxValue = strengthOf(maxResponse);
    // A flat frame has no corners at all (and relative thresholds of zero would take every pixel).
    if (!(maxValue > 0.f)) return out;
    out.maxStrength = maxValue;
    out.threshold = params.fraction * out.maxStrength;

    // Chen 2011 Fig. 6: corner threshold relative to the strongest corner; only 3x3 local maxima,
    // so one physical corner gives one point rather than a blob of strong pixels. Below `lowest` the
    // root is surely under the threshold (the factor is far wider than the root's rounding).
    const float lowest = out.threshold > 0.f ? out.threshold * out.threshold * 0.999f : 0.f;
    std::vector<Candidate> candidates;
    for (int y = inner.y; y < inner.y + inner.height; ++y) {
        const float* above = response.ptr<float>(y - 1);
        const float* r = response.ptr<float>(y);
        const float* below = response.ptr<float>(y + 1);
        for (int x = inner.x; x < inner.x + inner.width; ++x) {
            if (!(r[x] >= lowest)) continue;
            const float strength = strengthOf(r[x]);
            if (!(strength > 0.f && strength >= out.threshold)) continue;
            const float neighbourhood = std::max({above[x - 1], above[x], above[x + 1], r[x - 1], r[x], r[x + 1],
                                                  below[x - 1], below[x], below[x + 1]});
            if (strength >= strengthOf(neighbourhood)) candidates.push_back({strength, x, y});
        }
    }

    const std::vector<Candidate> kept = spacedStrongest(std::move(candidates), grey8.cols, grey8.rows, params);
    out.points.reserve(kept.size());
    out.strength.reserve(kept.size());
    for (const Candidate& c : kept) {
        out.points.emplace_back(float(c.x), float(c.y));
        out.strength.push_back(c.strength);
    }
    if (params.subpixel && !out.points.empty()) {
        std::vector<cv::Point2f> refined = out.points;
        cv::cornerSubPix(grey8, refined, cv::Size(kSubpixelHalfWindow, kSubpixelHalfWindow), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 20, 0.01));
        // On weak or edge-like corners the refinement can leave its window; such a point keeps its pixel.
        for (size_t i = 0; i < refined.size(); ++i) {
            const cv::Point2f d = refined[i] - out.points[i];
            if (std::isfinite(refined[i].x) && std::isfinite(refined[i].y) &&
                std::abs(d.x) <= kSubpixelHalfWindow && std::abs(d.y) <= kSubpixelHalfWindow)
                out.points[i] = refined[i];
        }
    }
    return out;
}

}  // namespace impasto
