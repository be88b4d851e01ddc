// The nearest-matches warp (Chen 2011 §3.2.3, eq. 7-12): each anchor by the best triangle of its k
// nearest matches, else a similarity fitted to them; and what needs no triangle at all.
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
#include "strokes/match_grids.hpp"
#include "strokes/warp_detail.hpp"

namespace impasto {

using warp_detail::anchorChunks;
using warp_detail::CandidateGrid;
using warp_detail::forEachAnchorChunk;
using warp_detail::insertNearest;
using warp_detail::kMaxNeighbours;
using warp_detail::PointGrid;

namespace {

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

// Anchors below this count are warped on the calling thread alone.
constexpr size_t kAnchorsPerThread = 4096;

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

namespace warp_detail {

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

}  // namespace warp_detail

std::vector<glm::vec2> warpByNearestMatches(const std::vector<glm::vec2>& anchors, const FeatureMatches& m,
                                            WarpStats* stats, const WarpParams& params) {
    WarpStats local;
    WarpStats& s = stats ? *stats : local;
    if (auto done = warp_detail::warpWithoutTriangles(anchors, m, s, params)) return std::move(*done);
    const PointGrid grid(m.previous);
    const int k = std::min(params.neighbours, int(m.previous.size()));
    // Worth building for many queries only.
    std::optional<CandidateGrid> fast;
    if (anchors.size() >= kAnchorsForCandidateGrid) fast.emplace(m.previous, anchors, k);
    std::vector<glm::vec2> out(anchors.size());
    std::vector<WarpStats> chunkStats(anchorChunks(anchors.size()));
    forEachAnchorChunk(anchors.size(), kAnchorsPerThread, [&](size_t chunk, size_t begin, size_t end) {
        AnchorWarper warper(m, grid, fast ? &*fast : nullptr, k, params);
        WarpStats stats;  // counted apart and stored once (forEachTask)
        for (size_t i = begin; i < end; ++i) out[i] = warper.warp(anchors[i], stats);
        chunkStats[chunk] = stats;
    });
    for (const WarpStats& c : chunkStats) {
        s.warped += c.warped;
        s.fallbackSimilarity += c.fallbackSimilarity;
        s.fallbackTranslation += c.fallbackTranslation;
        s.kept += c.kept;
    }
    return out;
}

}  // namespace impasto
