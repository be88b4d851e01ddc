#include "strokes/anchor_warp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <mutex>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "base/error.hpp"
#include "strokes/delaunay_mesh.hpp"
#include "strokes/parallel_tasks.hpp"

namespace impasto {
namespace {

constexpr int kMaxNeighbours = 32;

// Puts point i at squared distance d into the nearest-first lists dist/idx, which hold `found` of at
// most k entries: dropped when k are held and it is no nearer than the last.
void insertNearest(float d, int i, int k, int& found, float* dist, int* idx) {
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

double medianOf(std::vector<double> v) {
    const size_t n = v.size(), mid = n / 2;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(mid), v.end());
    if (n % 2) return v[mid];
    const double upper = v[mid];
    return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + std::ptrdiff_t(mid)));
}

// Component-wise median displacement of the given matches.
glm::dvec2 medianDisplacement(const FeatureMatches& m, const int* indices, int count) {
    std::vector<double> xs, ys;
    for (int q = 0; q < count; ++q) {
        const size_t i = indices ? size_t(indices[q]) : size_t(q);
        xs.push_back(double(m.current[i].x) - double(m.previous[i].x));
        ys.push_back(double(m.current[i].y) - double(m.previous[i].y));
    }
    return {medianOf(std::move(xs)), medianOf(std::move(ys))};
}

// Least-squares similarity (scale, rotation, translation) from the previous to the current positions
// of the given matches, applied to p; nullopt when the points coincide.
std::optional<glm::dvec2> similarityWarp(glm::dvec2 p, const FeatureMatches& m, const int* indices, int count) {
    glm::dvec2 c0(0.0), c1(0.0);
    for (int q = 0; q < count; ++q) {
        c0 += glm::dvec2(m.previous[size_t(indices[q])]);
        c1 += glm::dvec2(m.current[size_t(indices[q])]);
    }
    c0 /= double(count);
    c1 /= double(count);
    // As complex numbers: a = sum(conj(z) z') / sum(|z|^2) with z, z' relative to the centroids.
    double re = 0.0, im = 0.0, norm = 0.0;
    for (int q = 0; q < count; ++q) {
        const glm::dvec2 z = glm::dvec2(m.previous[size_t(indices[q])]) - c0;
        const glm::dvec2 w = glm::dvec2(m.current[size_t(indices[q])]) - c1;
        re += z.x * w.x + z.y * w.y;
        im += z.x * w.y - z.y * w.x;
        norm += z.x * z.x + z.y * z.y;
    }
    if (norm < 1e-9) return std::nullopt;
    re /= norm;
    im /= norm;
    const glm::dvec2 d = p - c0;
    return c1 + glm::dvec2(re * d.x - im * d.y, im * d.x + re * d.y);
}

struct Triangle {
    int a = -1, b = -1, c = -1;  // positions in the neighbour list
    glm::dvec3 uvw{0.0};
    double minCoordinate = -std::numeric_limits<double>::infinity();
};

// Anchors from this count on are looked up through a CandidateGrid.
constexpr size_t kAnchorsForCandidateGrid = 2048;

// Anchors below this count are warped on the calling thread alone (by the nearest matches, and in
// the mesh, which costs far less per anchor); threads take them in chunks.
constexpr size_t kAnchorsPerThread = 4096;
constexpr size_t kAnchorsPerMeshThread = 16384;
constexpr size_t kAnchorsPerChunk = 2048;

size_t anchorChunks(size_t anchors) { return (anchors + kAnchorsPerChunk - 1) / kAnchorsPerChunk; }

// fn(chunk, begin, end) for each chunk of kAnchorsPerChunk of `anchors`, on as many threads as give
// each at least `perThread`. Every anchor is moved on its own, so the threads take chunks as they come
// free (a thread the system holds up delays no fixed share); each chunk writes its own slots and
// counts, so the result never depends on the threads.
template <class Fn>
void forEachAnchorChunk(size_t anchors, size_t perThread, Fn&& fn) {
    forEachTask(anchorChunks(anchors), workerCount(anchors, perThread), [&](size_t chunk) {
        fn(chunk, chunk * kAnchorsPerChunk, std::min(anchors, (chunk + 1) * kAnchorsPerChunk));
    });
}

// Index of the pair q < r of neighbours: pairs ordered by r, then q (independent of the count).
constexpr int pairIndex(int q, int r) { return r * (r - 1) / 2 + q; }
constexpr size_t kMaxPairs = size_t(pairIndex(0, kMaxNeighbours));

// The triples a < b < c of the first n neighbours in order of rank sum a + b + c, ties in the order
// of three nested loops over a, then b, then c (`lex`: the position in that loop order), with the
// indices of their pairs (b, c) and (a, c).
struct TripleOrder {
    struct Entry {
        uint8_t a, b, c;
        uint16_t lex;
        uint16_t bc, ac;
    };
    std::vector<Entry> byRank;
};

// Built on first use for each count, once (thread-safe).
const TripleOrder& triplesOf(int n) {
    static std::array<TripleOrder, kMaxNeighbours + 1> all;
    static std::array<std::once_flag, kMaxNeighbours + 1> built;
    const size_t count = size_t(std::clamp(n, 0, kMaxNeighbours));
    std::call_once(built[count], [count] {
        std::vector<TripleOrder::Entry>& e = all[count].byRank;
        for (int a = 0; a < int(count); ++a)
            for (int b = a + 1; b < int(count); ++b)
                for (int c = b + 1; c < int(count); ++c)
                    e.push_back({uint8_t(a), uint8_t(b), uint8_t(c), uint16_t(e.size()), uint16_t(pairIndex(b, c)),
                                 uint16_t(pairIndex(a, c))});
        std::stable_sort(e.begin(), e.end(), [](const TripleOrder::Entry& x, const TripleOrder::Entry& y) {
            return x.a + x.b + x.c < y.a + y.b + y.c;
        });
    });
    return all[count];
}

// Moves the anchors the mesh does not hold, one at a time (Chen 2011 §3.2.3, by the nearest
// matches). Among the triangles of an anchor's k nearest matches that are not degenerate it picks:
// the three nearest when they contain it; else the containing one of least rank sum (the first in
// loop order a < b < c on ties); else the one that extrapolates least (largest smallest coordinate,
// the first in loop order on ties).
//
// One pass over the triangles by rank sum finds that, stopping at the first containing one. Eq.
// 10-12 share their terms: with D = P_q - P_r for a pair q < r of neighbours and E = P - P_r,
// N(q, r) = D.y E.x - D.x E.y is u's numerator for the pair (b, c) and minus v's for (a, c); det T
// and the differences D depend only on the neighbours and are kept while consecutive anchors (the
// points of one stroke) share them; the degeneracy test (three square roots) runs only for a
// triangle that would be picked. Every rounding step is the one barycentric() takes (a sign flip
// or swapped operands are exact), so the warp is the one trying every triangle gives, bit for bit.
class AnchorWarper {
public:
    AnchorWarper(const FeatureMatches& m, const PointGrid& grid, const CandidateGrid* candidates, int k,
                 const WarpParams& params)
        : m_(m), grid_(grid), candidates_(candidates), k_(k), params_(params) {
        const size_t triples = triplesOf(k).byRank.size();
        det_.resize(triples);
        degenerate_.resize(triples);
    }

    glm::vec2 warp(glm::vec2 anchor, WarpStats& s) {
        // A stroke's anchor is usually its first control point too: the same point, the same answer.
        if (hasLast_ && std::memcmp(&anchor, &lastAnchor_, sizeof anchor) == 0) {
            ++(s.*lastKind_);
            return lastWarped_;
        }
        hasLast_ = true;
        lastAnchor_ = anchor;
        lastWarped_ = warpNew(anchor, lastKind_);
        ++(s.*lastKind_);
        return lastWarped_;
    }

private:
    glm::vec2 warpNew(glm::vec2 anchor, int WarpStats::*& kind) {
        const glm::dvec2 p(anchor);
        std::array<int, kMaxNeighbours> nb{};
        const int found = candidates_ && candidates_->nearest(anchor, nb) ? k_ : grid_.nearest(anchor, k_, nb);
        if (found != found_ || !std::equal(nb.begin(), nb.begin() + found, nb_.begin())) prepare(nb, found);
        const Triangle best = found >= 3 ? pick(p) : Triangle{};
        if (best.a >= 0 && best.minCoordinate >= double(params_.minBarycentric)) {
            // Eq. 7-9 in the current frame: P' = u P1' + v P2' + w P3'.
            kind = &WarpStats::warped;
            return glm::vec2(best.uvw.x * cur_[size_t(best.a)] + best.uvw.y * cur_[size_t(best.b)] +
                             best.uvw.z * cur_[size_t(best.c)]);
        }
        // Far outside every usable triangle (§3.2.3: warping outside only works close to the
        // neighbours): a similarity fitted to all k neighbours extrapolates with 4 parameters, not 6.
        if (const auto q = similarityWarp(p, m_, nb.data(), found)) {
            kind = &WarpStats::fallbackSimilarity;
            return glm::vec2(*q);
        }
        // The neighbours coincide: only their shift is known.
        kind = &WarpStats::fallbackTranslation;
        return glm::vec2(p + medianDisplacement(m_, nb.data(), found));
    }

    enum : uint8_t { kUnknown = 0, kDegenerate = 1, kProper = 2 };

    void prepare(const std::array<int, kMaxNeighbours>& nb, int found) {
        nb_ = nb;
        found_ = found;
        for (int q = 0; q < found; ++q) {
            prev_[size_t(q)] = glm::dvec2(m_.previous[size_t(nb[size_t(q)])]);
            cur_[size_t(q)] = glm::dvec2(m_.current[size_t(nb[size_t(q)])]);
        }
        for (int r = 1, i = 0; r < found; ++r)  // i = pairIndex(q, r)
            for (int q = 0; q < r; ++q, ++i) {
                dx_[size_t(i)] = prev_[size_t(q)].x - prev_[size_t(r)].x;
                dy_[size_t(i)] = prev_[size_t(q)].y - prev_[size_t(r)].y;
            }
        order_ = &triplesOf(found);
        const TripleOrder::Entry* entries = order_->byRank.data();
        const size_t triples = order_->byRank.size();
        double* det = det_.data();
        for (size_t t = 0; t < triples; ++t) {
            const TripleOrder::Entry& e = entries[t];
            // Eq. 12: (x1 - x3)(y2 - y3) - (x2 - x3)(y1 - y3).
            det[t] = dx_[e.ac] * dy_[e.bc] - dx_[e.bc] * dy_[e.ac];
        }
        std::fill(degenerate_.begin(), degenerate_.begin() + std::ptrdiff_t(triples), uint8_t(kUnknown));
    }

    bool degenerate(size_t t, const TripleOrder::Entry& e) {
        if (degenerate_[t] == kUnknown)
            degenerate_[t] = nearlyDegenerate(prev_[e.a], prev_[e.b], prev_[e.c], params_.degenerateAreaFraction)
                                 ? kDegenerate
                                 : kProper;
        return degenerate_[t] == kDegenerate;
    }

    Triangle pick(glm::dvec2 p) {
        std::array<double, kMaxNeighbours> ex{}, ey{};
        for (int q = 0; q < found_; ++q) {
            ex[size_t(q)] = p.x - prev_[size_t(q)].x;
            ey[size_t(q)] = p.y - prev_[size_t(q)].y;
        }
        std::array<double, kMaxPairs> num;  // only the pairs of found_ neighbours are read
        for (int r = 1, i = 0; r < found_; ++r)  // i = pairIndex(q, r)
            for (int q = 0; q < r; ++q, ++i)
                num[size_t(i)] = dy_[size_t(i)] * ex[size_t(r)] - dx_[size_t(i)] * ey[size_t(r)];
        const TripleOrder::Entry* order = order_->byRank.data();
        const size_t triples = order_->byRank.size();
        Triangle outside;
        int outsideLex = std::numeric_limits<int>::max();
        const double* dets = det_.data();
        for (size_t t = 0; t < triples; ++t) {
            const double det = dets[t];
            if (det == 0.0) continue;
            const TripleOrder::Entry& e = order[t];
            // Eq. 10, 11 and u + v + w = 1. All three, then one test: whether the coordinates could
            // matter depends on the data, so early outs per coordinate would mostly be mispredicted
            // branches.
            const double v = -(num[e.ac] / det);
            const double u = num[e.bc] / det;
            const double w = 1.0 - u - v;
            const double lowest = std::min({u, v, w});
            // Outside triangles only ever raise the bar, and a containing one clears it (its lowest
            // coordinate is >= 0 > any outside one's).
            if (!(lowest > outside.minCoordinate) &&
                !(outside.a >= 0 && lowest == outside.minCoordinate && e.lex < outsideLex))
                continue;
            if (degenerate(t, e)) continue;
            // Containing P, and of the least rank sum so far: the first such in loop order.
            if (lowest >= 0.0) return {e.a, e.b, e.c, {u, v, w}, lowest};
            outside = {e.a, e.b, e.c, {u, v, w}, lowest};
            outsideLex = e.lex;
        }
        return outside;
    }

    const FeatureMatches& m_;
    const PointGrid& grid_;
    const CandidateGrid* candidates_;
    const int k_;
    const WarpParams& params_;
    bool hasLast_ = false;
    glm::vec2 lastAnchor_{0.f}, lastWarped_{0.f};
    int WarpStats::*lastKind_ = &WarpStats::warped;
    int found_ = -1;
    const TripleOrder* order_ = nullptr;  // triplesOf(found_)
    std::array<int, kMaxNeighbours> nb_{};
    std::array<glm::dvec2, kMaxNeighbours> prev_{}, cur_{};
    std::array<double, kMaxPairs> dx_{}, dy_{};  // P_q - P_r of the pair q < r of nb_
    std::vector<double> det_;                     // det T of each triple of nb_, by rank sum
    std::vector<uint8_t> degenerate_;
};

// The Delaunay triangulation of the previous frame's matches inside a box around them and the anchors
// (DelaunayMesh triangulates a rectangle), with a ring of vertices on the box's sides: its corners and
// kRingSegments - 1 points between each two. The ring moves as the nearest-matches rule moves a point
// there (`edgeWarp`), so the mesh's piecewise-affine map covers the whole box: inside the matches'
// hull it interpolates them, between the hull and the box it blends the hull's edge with that
// extrapolation, continuously either way.
class MatchMesh {
public:
    static constexpr int kRingSegments = 8;

    template <class EdgeWarp>
    MatchMesh(const FeatureMatches& m, const std::vector<glm::vec2>& anchors, double degenerateAreaFraction,
              EdgeWarp&& edgeWarp) {
        glm::vec2 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
        for (const glm::vec2& p : m.previous) {
            if (!(std::isfinite(p.x) && std::isfinite(p.y))) return;
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        // Anchors widen the box, but no further than the matches' own extent beyond them: an anchor
        // out there is left to the nearest-matches rule.
        const float reach = std::max({hi.x - lo.x, hi.y - lo.y, 16.f});
        const glm::vec2 limitLo = lo - reach, limitHi = hi + reach;
        for (const glm::vec2& p : anchors)
            if (p.x >= limitLo.x && p.y >= limitLo.y && p.x <= limitHi.x && p.y <= limitHi.y) {
                lo = glm::min(lo, p);
                hi = glm::max(hi, p);
            }
        origin_ = glm::floor(lo) - 1.f;
        const glm::vec2 size = glm::ceil(hi) + 1.f - origin_;
        if (!(size.x <= DelaunayMesh::kMaxSidePx && size.y <= DelaunayMesh::kMaxSidePx)) return;
        mesh_.emplace(size.x, size.y, m.previous.size() + 4 * kRingSegments);
        const auto add = [&](glm::dvec2 previous, glm::dvec2 current) {
            previous_.push_back(previous);
            current_.push_back(current);
        };
        for (int c = 0; c < DelaunayMesh::kCorners; ++c) {
            const glm::vec2 corner = mesh_->position(c) + origin_;
            add(corner, edgeWarp(corner));
        }
        for (int side = 0; side < 4; ++side)
            for (int i = 1; i < kRingSegments; ++i) {
                const glm::vec2 from = mesh_->position(side), to = mesh_->position((side + 1) % 4);
                const glm::vec2 q = from + (to - from) * (float(i) / float(kRingSegments));
                if (!mesh_->insert(q).existed) add(q + origin_, edgeWarp(q + origin_));
            }
        ringVertices_ = previous_.size();
        for (size_t i = 0; i < m.previous.size(); ++i)
            if (!mesh_->insert(m.previous[i] - origin_).existed) add(m.previous[i], m.current[i]);
        // Per triangle, once: its vertices in ascending order (so that a triangle's coordinates do not
        // depend on where the mesh starts it), or -1 first where it is a sliver.
        vertices_.resize(3 * size_t(mesh_->triangleCount()));
        for (int t = 0; t < mesh_->triangleCount(); ++t) {
            std::array<int, 3> v{mesh_->origin(3 * t), mesh_->origin(3 * t + 1), mesh_->origin(3 * t + 2)};
            std::sort(v.begin(), v.end());
            if (nearlyDegenerate(previous_[size_t(v[0])], previous_[size_t(v[1])], previous_[size_t(v[2])],
                                 degenerateAreaFraction))
                v[0] = -1;
            std::copy(v.begin(), v.end(), vertices_.begin() + 3 * std::ptrdiff_t(t));
        }
    }

    // p by eq. 7-12 in the mesh triangle holding it; nullopt where that is a sliver or p lies outside
    // the box. `hint`: the triangle of the last point asked about (-1 at first). Most points lie in
    // it (the next control point of a stroke), so it is tried first; else the walk to p starts there.
    std::optional<glm::vec2> warp(glm::vec2 p, int& hint) const {
        if (!mesh_) return std::nullopt;
        if (hint >= 0)
            if (const auto q = inTriangle(hint, p, true)) return q;
        const int t = mesh_->triangleAt(p - origin_, hint);
        if (t < 0) return std::nullopt;
        hint = t;
        return inTriangle(t, p, false);
    }

    std::vector<WarpTriangle> triangles() const {
        std::vector<WarpTriangle> out;
        if (!mesh_) return out;
        out.reserve(size_t(mesh_->triangleCount()));
        for (int t = 0; t < mesh_->triangleCount(); ++t) {
            WarpTriangle w;
            for (int k = 0; k < 3; ++k) {
                const size_t v = size_t(mesh_->origin(3 * t + k));
                w.previous[size_t(k)] = glm::vec2(previous_[v]);
                w.current[size_t(k)] = glm::vec2(current_[v]);
                w.ring = w.ring || v < ringVertices_;
            }
            w.sliver = vertices_[3 * size_t(t)] < 0;
            out.push_back(w);
        }
        return out;
    }

private:
    // Eq. 7-12 in triangle t unless it is a sliver, or (with mustHold) p lies outside it.
    std::optional<glm::vec2> inTriangle(int t, glm::vec2 p, bool mustHold) const {
        const int* v = &vertices_[3 * size_t(t)];
        if (v[0] < 0) return std::nullopt;
        const size_t a = size_t(v[0]), b = size_t(v[1]), c = size_t(v[2]);
        const auto uvw = barycentric(glm::dvec2(p), previous_[a], previous_[b], previous_[c]);
        if (!uvw || (mustHold && std::min({uvw->x, uvw->y, uvw->z}) < 0.0)) return std::nullopt;
        return glm::vec2(uvw->x * current_[a] + uvw->y * current_[b] + uvw->z * current_[c]);
    }

    glm::vec2 origin_{0.f};                          // of the box, in image coordinates
    std::optional<DelaunayMesh> mesh_;               // none when a match is not finite or the box is too large
    std::vector<glm::dvec2> previous_, current_;     // per mesh vertex: the ring, then the matches
    size_t ringVertices_ = 0;                        // the box's corners and the ring come first
    std::vector<int> vertices_;                      // per triangle: three vertices ascending, or -1 first
};

}  // namespace

std::optional<glm::dvec3> barycentric(glm::dvec2 p, glm::dvec2 p1, glm::dvec2 p2, glm::dvec2 p3) {
    // Chen 2011 eq. 12: det T with T = [x1-x3 x2-x3; y1-y3 y2-y3].
    const double det = (p1.x - p3.x) * (p2.y - p3.y) - (p2.x - p3.x) * (p1.y - p3.y);
    if (det == 0.0) return std::nullopt;
    // Eq. 10 and 11, then w = 1 - u - v so that u + v + w = 1 (eq. 7).
    const double u = ((p2.y - p3.y) * (p.x - p3.x) + (p3.x - p2.x) * (p.y - p3.y)) / det;
    const double v = ((p3.y - p1.y) * (p.x - p3.x) + (p1.x - p3.x) * (p.y - p3.y)) / det;
    return glm::dvec3(u, v, 1.0 - u - v);
}

bool nearlyDegenerate(glm::dvec2 p1, glm::dvec2 p2, glm::dvec2 p3, double areaFraction) {
    const double meanSide = (glm::length(p2 - p1) + glm::length(p3 - p2) + glm::length(p1 - p3)) / 3.0;
    if (meanSide <= 1e-9) return true;
    const double area = 0.5 * std::abs((p2.x - p1.x) * (p3.y - p1.y) - (p3.x - p1.x) * (p2.y - p1.y));
    return area < areaFraction * (std::sqrt(3.0) / 4.0) * meanSide * meanSide;
}

namespace {

// Checks the arguments and handles what needs no triangle: nullopt where triangles are to be found.
std::optional<std::vector<glm::vec2>> warpWithoutTriangles(const std::vector<glm::vec2>& anchors,
                                                           const FeatureMatches& m, WarpStats& s,
                                                           const WarpParams& params) {
    if (m.previous.size() != m.current.size()) throw Error("warp: feature matches of unequal length");
    if (params.neighbours < 3 || params.neighbours > kMaxNeighbours)
        throw UsageError("warp: neighbours must be in [3, " + std::to_string(kMaxNeighbours) + "]");
    const int matches = int(m.previous.size());
    // No matches: nothing says where anything went, so anchors stay (tracking lost, §3.2.3 last paragraph).
    if (matches == 0) {
        s.kept += int(anchors.size());
        return anchors;
    }
    // One or two matches: no triangle and no reliable rotation; the scene moves by their median shift.
    if (matches < 3) {
        const glm::dvec2 shift = medianDisplacement(m, nullptr, matches);
        std::vector<glm::vec2> out;
        out.reserve(anchors.size());
        for (const glm::vec2& a : anchors) out.push_back(glm::vec2(glm::dvec2(a) + shift));
        s.fallbackTranslation += int(anchors.size());
        return out;
    }
    return std::nullopt;
}

}  // namespace

std::vector<glm::vec2> warpByNearestMatches(const std::vector<glm::vec2>& anchors, const FeatureMatches& m,
                                            WarpStats* stats, const WarpParams& params) {
    WarpStats local;
    WarpStats& s = stats ? *stats : local;
    if (auto done = warpWithoutTriangles(anchors, m, s, params)) return std::move(*done);
    const PointGrid grid(m.previous);
    const int k = std::min(params.neighbours, int(m.previous.size()));
    // Worth building for many queries only.
    std::optional<CandidateGrid> fast;
    if (anchors.size() >= kAnchorsForCandidateGrid) fast.emplace(m.previous, anchors, k);
    std::vector<glm::vec2> out(anchors.size());
    std::vector<WarpStats> chunkStats(anchorChunks(anchors.size()));
    forEachAnchorChunk(anchors.size(), kAnchorsPerThread, [&](size_t chunk, size_t begin, size_t end) {
        AnchorWarper warper(m, grid, fast ? &*fast : nullptr, k, params);
        for (size_t i = begin; i < end; ++i) out[i] = warper.warp(anchors[i], chunkStats[chunk]);
    });
    for (const WarpStats& c : chunkStats) {
        s.warped += c.warped;
        s.fallbackSimilarity += c.fallbackSimilarity;
        s.fallbackTranslation += c.fallbackTranslation;
        s.kept += c.kept;
    }
    return out;
}

namespace {

// The mesh of warpAnchors, its ring moved by the nearest matches (the ring's vertices are no anchors:
// their counts are not kept).
MatchMesh meshFor(const std::vector<glm::vec2>& anchors, const FeatureMatches& m, const WarpParams& params) {
    const PointGrid grid(m.previous);
    WarpStats ringStats;
    AnchorWarper ringWarper(m, grid, nullptr, std::min(params.neighbours, int(m.previous.size())), params);
    return MatchMesh(m, anchors, params.degenerateAreaFraction,
                     [&](glm::vec2 p) { return glm::dvec2(ringWarper.warp(p, ringStats)); });
}

}  // namespace

std::vector<WarpTriangle> warpMesh(const std::vector<glm::vec2>& anchors, const FeatureMatches& m,
                                   const WarpParams& params) {
    WarpStats unused;
    if (warpWithoutTriangles(anchors, m, unused, params)) return {};
    return meshFor(anchors, m, params).triangles();
}

std::vector<glm::vec2> warpAnchors(const std::vector<glm::vec2>& anchors, const FeatureMatches& m,
                                   WarpStats* stats, const WarpParams& params) {
    WarpStats local;
    WarpStats& s = stats ? *stats : local;
    if (auto done = warpWithoutTriangles(anchors, m, s, params)) return std::move(*done);

    // A chunk's walks start where its last one ended.
    const MatchMesh mesh = meshFor(anchors, m, params);
    std::vector<glm::vec2> out(anchors.size());
    std::vector<uint8_t> moved(anchors.size(), 0);
    std::vector<int> chunkInMesh(anchorChunks(anchors.size()), 0);
    forEachAnchorChunk(anchors.size(), kAnchorsPerMeshThread, [&](size_t chunk, size_t begin, size_t end) {
        int hint = -1;
        for (size_t i = begin; i < end; ++i)
            if (const auto q = mesh.warp(anchors[i], hint)) {
                out[i] = *q;
                moved[i] = 1;
                ++chunkInMesh[chunk];
            }
    });
    for (int c : chunkInMesh) s.inMesh += c;
    s.warped += s.inMesh;

    // The rest (far out, or in a sliver) by their nearest matches.
    std::vector<size_t> rest;
    std::vector<glm::vec2> restAnchors;
    for (size_t i = 0; i < anchors.size(); ++i)
        if (!moved[i]) {
            rest.push_back(i);
            restAnchors.push_back(anchors[i]);
        }
    if (rest.empty()) return out;
    const std::vector<glm::vec2> restMoved = warpByNearestMatches(restAnchors, m, &s, params);
    for (size_t j = 0; j < rest.size(); ++j) out[rest[j]] = restMoved[j];
    return out;
}

}  // namespace impasto
