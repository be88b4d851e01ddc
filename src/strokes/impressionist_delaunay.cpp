#include "strokes/impressionist_delaunay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_set>

#include <opencv2/imgproc.hpp>

#include "impasto/error.hpp"

namespace impasto {

namespace {

uint32_t spreadBits(uint32_t v) {
    v &= 0xFFFF;
    v = (v | (v << 8)) & 0x00FF00FF;
    v = (v | (v << 4)) & 0x0F0F0F0F;
    v = (v | (v << 2)) & 0x33333333;
    v = (v | (v << 1)) & 0x55555555;
    return v;
}

// Z-order key on a 1/4 px lattice (16 bits per axis covers 16k px).
uint32_t mortonKey(glm::vec2 p) {
    const auto q = [](float v) { return uint32_t(std::clamp(v * 4.f, 0.f, 65535.f)); };
    return spreadBits(q(p.x)) | (spreadBits(q(p.y)) << 1);
}

float triangleArea(cv::Point2f a, cv::Point2f b, cv::Point2f c) {
    return 0.5f * std::abs((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
}

// Where a too-large triangle gets its new vertex. Triangle ([Shewchuk96], whose -a switch the paper used)
// inserts circumcentres: they fall far from every vertex, so refinement yields well-shaped triangles near
// the area bound instead of the crowded slivers repeated centroid splits make along the frame border.
// A near-degenerate triangle (circumcentre far away) falls back to its centroid.
cv::Point2f steinerPoint(cv::Point2f a, cv::Point2f b, cv::Point2f c, int width, int height) {
    const cv::Point2f centroid = (a + b + c) / 3.f;
    const double bx = b.x - a.x, by = b.y - a.y, cx = c.x - a.x, cy = c.y - a.y;
    const double d = 2.0 * (bx * cy - by * cx);
    if (std::abs(d) < 1e-9) return centroid;
    const double b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
    const cv::Point2f cc(float(a.x + (cy * b2 - by * c2) / d), float(a.y + (bx * c2 - cx * b2) / d));
    // Outside the frame: Ruppert-style, split the frame border instead (the circumcentre pulled onto it),
    // so the border gets its own vertices rather than slivers fanning out from the corners.
    const float far = 4.f * std::sqrt(float(b2 + c2));
    if (std::abs(cc.x - centroid.x) > far || std::abs(cc.y - centroid.y) > far) return centroid;
    return {std::clamp(cc.x, 0.f, float(width) - 1e-3f), std::clamp(cc.y, 0.f, float(height) - 1e-3f)};
}

// Subdiv2D numbers the three outer "infinite" vertices 1-3 (0 is unused); real points start at 4.
constexpr int kFirstReal = 4;

}  // namespace

DelaunayRefinement refineByArea(const std::vector<glm::vec2>& points, int width, int height, float maxArea,
                                int maxRounds) {
    if (width <= 0 || height <= 0) throw Error("refineByArea: empty frame");
    if (!(maxArea > 0.f)) throw Error("refineByArea: maxArea must be > 0");
    DelaunayRefinement result;
    const int n = int(points.size());
    cv::Subdiv2D subdiv(cv::Rect(-1, -1, width + 3, height + 3));
    std::vector<int> owner;  // vertex id -> point index (n + k for added[k]), -1 for corners and outer ones
    const auto own = [&](int vertex, int index) {
        if (vertex >= int(owner.size())) owner.resize(size_t(vertex) + 1, -1);
        owner[size_t(vertex)] = index;
    };

    // §3.C: the corners make the triangulation cover the whole frame even when the flow pulled the
    // strokes away from its border. Triangle [Shewchuk96] always has the convex hull's edges; Subdiv2D
    // does not: it triangulates inside three far "outer" vertices, and a long hull edge (a whole side of
    // the frame) has a circumcircle that swallows one of them, so the strip between the side and the
    // strokes is covered by outer triangles that the area test never sees. Guard vertices along the
    // sides, a stroke spacing apart, make those hull triangles small and real. Like the corners they
    // are not strokes.
    const float guardStep = std::max(1.f, std::sqrt(2.f * maxArea));
    const auto guardSide = [&](cv::Point2f from, cv::Point2f to) {
        const float len = float(cv::norm(to - from));
        const int steps = std::max(1, int(std::ceil(len / guardStep)));
        for (int k = 0; k < steps; ++k) own(subdiv.insert(from + (to - from) * (float(k) / float(steps))), -1);
    };
    const cv::Point2f c00{0.f, 0.f}, c10{float(width), 0.f}, c11{float(width), float(height)}, c01{0.f, float(height)};
    guardSide(c00, c10);
    guardSide(c10, c11);
    guardSide(c11, c01);
    guardSide(c01, c00);
    std::vector<int> order(static_cast<size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::vector<uint32_t> keys(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) keys[size_t(i)] = mortonKey(points[size_t(i)]);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return keys[size_t(a)] < keys[size_t(b)]; });
    for (int i : order) {
        const glm::vec2 p = points[size_t(i)];
        const int v = subdiv.insert(cv::Point2f(p.x, p.y));
        if (v < int(owner.size()) && owner[size_t(v)] != -1) {
            result.edges.emplace_back(owner[size_t(v)], i);  // same position: a zero-length edge
        } else if (v < int(owner.size()) && owner[size_t(v)] == -1 && v >= kFirstReal) {
            continue;  // on a corner or guard: no vertex of its own; the closeness test cannot see it
        } else {
            own(v, i);
        }
    }

    const auto isReal = [&](int v) { return v >= kFirstReal; };
    cv::Point2f pa, pb, pc;
    // One triangle: the left face of edge e. Returns false for faces touching the outer vertices.
    const auto faceOf = [&](int e, int& a, int& b, int& c) {
        const int e2 = subdiv.getEdge(e, cv::Subdiv2D::NEXT_AROUND_LEFT);
        a = subdiv.edgeOrg(e, &pa);
        b = subdiv.edgeOrg(e2, &pb);
        c = subdiv.edgeDst(e2, &pc);
        return isReal(a) && isReal(b) && isReal(c);
    };

    std::vector<int> leading;
    subdiv.getLeadingEdgeList(leading);
    std::vector<cv::Point2f> centroids;
    for (int e : leading) {
        int a, b, c;
        if (faceOf(e, a, b, c) && triangleArea(pa, pb, pc) > maxArea) centroids.push_back(steinerPoint(pa, pb, pc, width, height));
    }
    for (int round = 0; round < maxRounds && !centroids.empty(); ++round) {
        ++result.rounds;
        std::vector<int> fresh;
        for (const cv::Point2f& p : centroids) {
            const int v = subdiv.insert(p);
            if (v < int(owner.size()) && (owner[size_t(v)] != -1 || v < kFirstReal)) continue;  // existed already
            if (v < int(owner.size()) && owner[size_t(v)] == -1 && v >= kFirstReal) continue;
            own(v, n + int(result.added.size()));
            result.added.push_back({p.x, p.y});
            fresh.push_back(v);
        }
        // Only triangles around this round's vertices can be new (Delaunay insertion re-triangulates the
        // cavity as a star around the inserted point).
        centroids.clear();
        std::unordered_set<uint64_t> seen;
        for (int v : fresh) {
            int e0 = 0;
            subdiv.getVertex(v, &e0);
            int e = e0;
            do {
                int a, b, c;
                if (faceOf(e, a, b, c) && triangleArea(pa, pb, pc) > maxArea) {
                    int ids[3] = {a, b, c};
                    std::sort(ids, ids + 3);
                    const uint64_t key = (uint64_t(ids[0]) << 42) | (uint64_t(ids[1]) << 21) | uint64_t(ids[2]);
                    if (seen.insert(key).second) centroids.push_back(steinerPoint(pa, pb, pc, width, height));
                }
                e = subdiv.getEdge(e, cv::Subdiv2D::NEXT_AROUND_ORG);
            } while (e != e0);
        }
    }

    // The edge list for the closeness test: each triangle's edges between two strokes. Interior edges
    // come twice; the second visit finds the pair already resolved.
    subdiv.getLeadingEdgeList(leading);
    for (int e : leading) {
        int ids[3];
        if (!faceOf(e, ids[0], ids[1], ids[2])) continue;
        for (int k = 0; k < 3; ++k) {
            const int a = ids[k], b = ids[(k + 1) % 3];
            const int oa = a < int(owner.size()) ? owner[size_t(a)] : -1;
            const int ob = b < int(owner.size()) ? owner[size_t(b)] : -1;
            if (oa >= 0 && ob >= 0) result.edges.emplace_back(oa, ob);
        }
    }
    return result;
}

}  // namespace impasto
