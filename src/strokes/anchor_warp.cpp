#include "strokes/anchor_warp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "impasto/error.hpp"

namespace impasto {
namespace {

constexpr int kMaxNeighbours = 32;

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
                        insert(d.x * d.x + d.y * d.y, i, k, found, dist, out);
                    }
                }
            }
        }
        return found;
    }

private:
    static float sq(float v) { return v * v; }

    static void insert(float d, int i, int k, int& found, std::array<float, kMaxNeighbours>& dist,
                       std::array<int, kMaxNeighbours>& idx) {
        if (found == k && d >= dist[size_t(k - 1)]) return;
        int pos = found < k ? found++ : k - 1;
        while (pos > 0 && dist[size_t(pos - 1)] > d) {
            dist[size_t(pos)] = dist[size_t(pos - 1)];
            idx[size_t(pos)] = idx[size_t(pos - 1)];
            --pos;
        }
        dist[size_t(pos)] = d;
        idx[size_t(pos)] = i;
    }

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

std::vector<glm::vec2> warpAnchors(const std::vector<glm::vec2>& anchors, const FeatureMatches& m,
                                   WarpStats* stats, const WarpParams& params) {
    if (m.previous.size() != m.current.size()) throw Error("warp: feature matches of unequal length");
    if (params.neighbours < 3 || params.neighbours > kMaxNeighbours)
        throw UsageError("warp: neighbours must be in [3, " + std::to_string(kMaxNeighbours) + "]");
    WarpStats local;
    WarpStats& s = stats ? *stats : local;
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

    const PointGrid grid(m.previous);
    const int k = std::min(params.neighbours, matches);
    std::array<int, kMaxNeighbours> nb{};
    std::vector<glm::vec2> out;
    out.reserve(anchors.size());
    for (const glm::vec2& anchor : anchors) {
        const glm::dvec2 p(anchor);
        const int found = grid.nearest(anchor, k, nb);
        const auto prev = [&](int q) { return glm::dvec2(m.previous[size_t(nb[size_t(q)])]); };
        const auto cur = [&](int q) { return glm::dvec2(m.current[size_t(nb[size_t(q)])]); };
        const auto tryTriangle = [&](int a, int b, int c) -> Triangle {
            Triangle t;
            if (nearlyDegenerate(prev(a), prev(b), prev(c), params.degenerateAreaFraction)) return t;
            const auto uvw = barycentric(p, prev(a), prev(b), prev(c));
            if (!uvw) return t;
            t = {a, b, c, *uvw, std::min({uvw->x, uvw->y, uvw->z})};
            return t;
        };

        // Chen 2011 §3.2.3: the three nearest matches, when they form a proper triangle around P.
        Triangle best = tryTriangle(0, 1, 2);
        if (best.a < 0 || best.minCoordinate < 0.0) {
            // Otherwise another triple of the k nearest: one containing P (interpolation keeps match
            // noise from being amplified), the nearest such; failing that, the least extrapolating one.
            Triangle outside = best, inside;
            int insideRank = std::numeric_limits<int>::max();
            for (int a = 0; a < found; ++a)
                for (int b = a + 1; b < found; ++b)
                    for (int c = b + 1; c < found; ++c) {
                        const Triangle t = tryTriangle(a, b, c);
                        if (t.a < 0) continue;
                        if (t.minCoordinate >= 0.0 && a + b + c < insideRank) {
                            inside = t;
                            insideRank = a + b + c;
                        } else if (t.minCoordinate > outside.minCoordinate) {
                            outside = t;
                        }
                    }
            best = inside.a >= 0 ? inside : outside;
        }

        if (best.a >= 0 && best.minCoordinate >= double(params.minBarycentric)) {
            // Eq. 7-9 in the current frame: P' = u P1' + v P2' + w P3'.
            out.push_back(glm::vec2(best.uvw.x * cur(best.a) + best.uvw.y * cur(best.b) + best.uvw.z * cur(best.c)));
            ++s.warped;
            continue;
        }
        // Far outside every usable triangle (§3.2.3: warping outside only works close to the
        // neighbours): a similarity fitted to all k neighbours extrapolates with 4 parameters, not 6.
        if (const auto q = similarityWarp(p, m, nb.data(), found)) {
            out.push_back(glm::vec2(*q));
            ++s.fallbackSimilarity;
            continue;
        }
        // The neighbours coincide: only their shift is known.
        out.push_back(glm::vec2(p + medianDisplacement(m, nb.data(), found)));
        ++s.fallbackTranslation;
    }
    return out;
}

}  // namespace impasto
