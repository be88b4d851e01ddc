// k-nearest queries over the previous frame's feature matches, for the nearest-matches warp
// (nearest_match_warp.cpp): a uniform grid for any query, and a grid of candidates per cell that
// answers the many queries of one warp faster, with the same answers.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

namespace impasto::warp_detail {

constexpr int kMaxNeighbours = 32;  // the most matches a query (WarpParams::neighbours) may ask for

// Puts point i at squared distance d into the nearest-first lists dist/idx, which hold `found` of at
// most k entries: dropped when k are held and it is no nearer than the last.
inline void insertNearest(float d, int i, int k, int& found, float* dist, int* idx) {
    if (found == k && d >= dist[k - 1]) return;
    int pos = found < k ? found++ : k - 1;
    while (pos > 0 && dist[pos - 1] > d) {
        dist[pos] = dist[pos - 1];
        idx[pos] = idx[pos - 1];
        --pos;
    }
    dist[pos] = d;
    idx[pos] = i;
}

// Uniform grid over the previous-frame matches, built once per warp: k-nearest queries by growing
// square rings of cells (as fast as a k-d tree here, ~0.2 us per query, and far simpler).
class PointGrid {
public:
    explicit PointGrid(const std::vector<glm::vec2>& points) : points_(points) {
        glm::vec2 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
        for (const glm::vec2& p : points) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        origin_ = lo;
        const glm::vec2 extent = glm::max(hi - lo, glm::vec2(1.f));
        // About two points per cell.
        cell_ = std::max(1.f, std::sqrt(extent.x * extent.y * 2.f / float(points.size())));
        width_ = int(extent.x / cell_) + 1;
        height_ = int(extent.y / cell_) + 1;
        start_.assign(size_t(width_) * size_t(height_) + 1, 0);
        std::vector<int> cellOf(points.size());
        for (size_t i = 0; i < points.size(); ++i) {
            cellOf[i] = cellIndex(cellX(points[i].x), cellY(points[i].y));
            ++start_[size_t(cellOf[i]) + 1];
        }
        for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
        order_.resize(points.size());
        std::vector<int> fill(start_.begin(), start_.end() - 1);
        for (size_t i = 0; i < points.size(); ++i) order_[size_t(fill[size_t(cellOf[i])]++)] = int(i);
    }

    // Indices of the k nearest points to q, nearest first.
    int nearest(glm::vec2 q, int k, std::array<int, kMaxNeighbours>& out) const {
        std::array<float, kMaxNeighbours> dist{};
        int found = 0;
        const int qx = int(std::floor((q.x - origin_.x) / cell_)), qy = int(std::floor((q.y - origin_.y) / cell_));
        // Rings nearer than the grid are empty: start at the first ring that touches it.
        const int dx = qx < 0 ? -qx : (qx >= width_ ? qx - width_ + 1 : 0);
        const int dy = qy < 0 ? -qy : (qy >= height_ ? qy - height_ + 1 : 0);
        const int lastRing = std::max({std::abs(qx), std::abs(qx - width_ + 1), std::abs(qy), std::abs(qy - height_ + 1)});
        for (int r = std::max(dx, dy); r <= lastRing; ++r) {
            // Points in ring r+1 or beyond are at least r cells away.
            if (found == k && dist[size_t(k - 1)] <= sq(float(r - 1) * cell_) && r > 0) break;
            for (int y = qy - r; y <= qy + r; ++y) {
                if (y < 0 || y >= height_) continue;
                const bool edgeRow = y == qy - r || y == qy + r;
                for (int x = qx - r; x <= qx + r; x += (edgeRow || r == 0) ? 1 : 2 * r) {
                    if (x < 0 || x >= width_) continue;
                    const int c = cellIndex(x, y);
                    for (int s = start_[size_t(c)]; s < start_[size_t(c) + 1]; ++s) {
                        const int i = order_[size_t(s)];
                        const glm::vec2 d = points_[size_t(i)] - q;
                        insertNearest(d.x * d.x + d.y * d.y, i, k, found, dist.data(), out.data());
                    }
                }
            }
        }
        return found;
    }

private:
    static float sq(float v) { return v * v; }

    int cellX(float x) const { return std::clamp(int((x - origin_.x) / cell_), 0, width_ - 1); }
    int cellY(float y) const { return std::clamp(int((y - origin_.y) / cell_), 0, height_ - 1); }
    int cellIndex(int x, int y) const { return y * width_ + x; }

    const std::vector<glm::vec2>& points_;
    glm::vec2 origin_{0.f};
    float cell_ = 1.f;
    int width_ = 1, height_ = 1;
    std::vector<int> start_;  // points of cell c: order_[start_[c] .. start_[c+1])
    std::vector<int> order_;
};

// The same k nearest matches as PointGrid::nearest, found faster for the many queries of one warp.
// A grid of small cells over the queries keeps for each cell the only matches that can be among the
// k + 1 nearest of a point in it: those within d + 2h of its centre, d the centre's (k+1)-th nearest
// distance and h the cell's half-diagonal (plus a margin). A query ranks those by the squared
// distance PointGrid computes. The k nearest by that distance are the ones PointGrid returns
// unless two of the k + 1 nearest are (nearly) tied: then PointGrid's visiting order, or where its
// ring search stops, may decide between them, so such a query asks PointGrid itself.
class CandidateGrid {
public:
    CandidateGrid(const std::vector<glm::vec2>& points, const std::vector<glm::vec2>& queries, int k) : k_(k) {
        const size_t n = points.size();
        glm::vec2 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
        for (const glm::vec2& q : queries)
            if (std::isfinite(q.x) && std::isfinite(q.y)) {
                lo = glm::min(lo, q);
                hi = glm::max(hi, q);
            }
        if (!(lo.x <= hi.x) || n == 0) return;
        glm::vec2 mlo(std::numeric_limits<float>::max()), mhi(std::numeric_limits<float>::lowest());
        for (const glm::vec2& p : points) {
            mlo = glm::min(mlo, p);
            mhi = glm::max(mhi, p);
        }
        // Cells of about half the matches' spacing: few candidates per cell, few cells to fill.
        const glm::vec2 mext = glm::max(mhi - mlo, glm::vec2(1.f));
        const float spacing = std::sqrt(mext.x * mext.y / float(n));
        const glm::vec2 extent = glm::max(hi - lo, glm::vec2(1.f));
        cell_ = std::max({4.f, 0.5f * spacing, std::sqrt(extent.x * extent.y / 4096.f)});
        origin_ = lo;
        width_ = int(extent.x / cell_) + 1;
        height_ = int(extent.y / cell_) + 1;
        const size_t kk = std::min(size_t(k) + 1, n);
        const float reach = 2.f * 0.70711f * cell_;
        start_.assign(size_t(width_) * size_t(height_) + 1, 0);
        std::vector<float> d(n), sorted(n);
        std::vector<std::pair<float, int>> near;
        for (int cy = 0; cy < height_; ++cy)
            for (int cx = 0; cx < width_; ++cx) {
                const glm::vec2 c = origin_ + (glm::vec2(float(cx), float(cy)) + 0.5f) * cell_;
                for (size_t i = 0; i < n; ++i) {
                    const glm::vec2 v = points[i] - c;
                    d[i] = v.x * v.x + v.y * v.y;
                }
                std::copy(d.begin(), d.end(), sorted.begin());
                std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(kk - 1), sorted.end());
                const float radius = (std::sqrt(sorted[kk - 1]) + reach) * 1.001f + 1.f;
                const float r2 = radius * radius;
                near.clear();
                for (size_t i = 0; i < n; ++i)
                    if (d[i] <= r2) near.emplace_back(d[i], int(i));
                std::sort(near.begin(), near.end());
                for (const auto& [dc, i] : near) {
                    x_.push_back(points[size_t(i)].x);
                    y_.push_back(points[size_t(i)].y);
                    fromCentre_.push_back(std::sqrt(dc));
                    index_.push_back(i);
                }
                start_[size_t(cy) * size_t(width_) + size_t(cx) + 1] = int(index_.size());
            }
        ready_ = true;
    }

    // The k nearest of q into out, nearest first; false where PointGrid must answer.
    bool nearest(glm::vec2 q, std::array<int, kMaxNeighbours>& out) const {
        if (!ready_ || !(std::isfinite(q.x) && std::isfinite(q.y))) return false;
        const int cx = int((q.x - origin_.x) / cell_), cy = int((q.y - origin_.y) / cell_);
        if (cx < 0 || cy < 0 || cx >= width_ || cy >= height_) return false;
        const int c = cy * width_ + cx;
        const int begin = start_[size_t(c)], end = start_[size_t(c) + 1];
        const int want = std::min(k_ + 1, end - begin);
        // Candidates come nearest to the cell's centre first; one further than `offset` plus the
        // (k+1)-th distance so far, by a wide margin, cannot be among the k + 1 nearest of q.
        const glm::vec2 centre = origin_ + (glm::vec2(float(cx), float(cy)) + 0.5f) * cell_;
        const float offset = glm::length(q - centre) * 1.001f + 0.01f;
        std::array<float, kMaxNeighbours + 1> dist;
        std::array<int, kMaxNeighbours + 1> idx;
        int found = 0;
        for (int s = begin; s < end; ++s) {
            if (found == want) {
                const float gap = fromCentre_[size_t(s)] - offset;
                if (gap > 0.f && gap * gap > dist[size_t(want - 1)] * 1.001f + 0.01f) break;
            }
            const float dx = x_[size_t(s)] - q.x, dy = y_[size_t(s)] - q.y;
            insertNearest(dx * dx + dy * dy, index_[size_t(s)], want, found, dist.data(), idx.data());
        }
        if (found < k_) return false;
        for (int i = 0; i + 1 < found; ++i)
            if (dist[size_t(i + 1)] - dist[size_t(i)] <= 1e-4f * dist[size_t(i + 1)] + 1e-2f) return false;
        std::copy(idx.begin(), idx.begin() + k_, out.begin());
        return true;
    }

private:
    int k_;
    bool ready_ = false;
    glm::vec2 origin_{0.f};
    float cell_ = 1.f;
    int width_ = 0, height_ = 0;
    std::vector<int> start_;  // candidates of cell c: [start_[c], start_[c + 1])
    std::vector<float> x_, y_, fromCentre_;  // candidates: position and distance from their cell's centre
    std::vector<int> index_;
};

}  // namespace impasto::warp_detail
