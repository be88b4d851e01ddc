#include "strokes/impressionist_delaunay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_set>

#include <glm/vec2.hpp>
#include <glm/ext/vector_double2.hpp>
#include <glm/geometric.hpp>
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

// Subdiv2D with its vertex and edge arrays sized up front: one allocation each per frame instead of a
// doubling chain of ever larger ones, which leaves a long clip's heap fragmented (resident memory creeps).
class SizedSubdiv : public cv::Subdiv2D {
public:
    SizedSubdiv(cv::Rect rect, size_t vertices) : cv::Subdiv2D(rect) {
        vtx.reserve(vertices + 8);
        qedges.reserve(3 * vertices + 16);  // a planar triangulation has < 3 V edges
    }
};

double cross(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

}  // namespace

RemovalCost removalCost(glm::vec2 centre, const std::vector<glm::vec2>& ring, const std::vector<char>& ringIsStroke) {
    constexpr float kInf = std::numeric_limits<float>::infinity();
    RemovalCost cost{kInf, kInf, kInf};
    if (ring.size() < 3) return cost;
    std::vector<glm::dvec2> poly(ring.begin(), ring.end());
    std::vector<char> stroke = ringIsStroke.empty() ? std::vector<char>(ring.size(), 1) : ringIsStroke;
    double signedArea = 0.0;
    for (size_t i = 0; i < poly.size(); ++i) signedArea += cross({0.0, 0.0}, poly[i], poly[(i + 1) % poly.size()]);
    const double orient = signedArea >= 0.0 ? 1.0 : -1.0;
    const glm::dvec2 p(centre);
    double maxArea = 0.0, maxRadius2 = 0.0, maxBorder = 0.0;
    const auto take = [&](size_t ia, size_t ib, size_t ic) {
        const glm::dvec2 a = poly[ia], b = poly[ib], c = poly[ic];
        const double area = 0.5 * std::abs(cross(a, b, c));
        maxArea = std::max(maxArea, area);
        if (stroke[ia] && stroke[ib] && stroke[ic]) {
            const glm::dvec2 ab = b - a, bc = c - b, ca = a - c;
            const double r2 = area > 0.0 ? glm::dot(ab, ab) * glm::dot(bc, bc) * glm::dot(ca, ca) / (16.0 * area * area)
                                         : std::numeric_limits<double>::infinity();
            maxRadius2 = std::max(maxRadius2, r2);
        } else {
            maxBorder = std::max(maxBorder, area);
        }
    };
    while (poly.size() > 3) {
        const size_t k = poly.size();
        size_t best = k;
        double bestPower = 0.0;
        for (size_t i = 0; i < k; ++i) {
            const glm::dvec2 a = poly[(i + k - 1) % k], b = poly[i], c = poly[(i + 1) % k];
            if (orient * cross(a, b, c) <= 1e-12) continue;  // reflex or flat: not an ear
            // Power of p with respect to the circumcircle of (a, b, c): |p - o|^2 - R^2.
            const glm::dvec2 ab = b - a, ac = c - a;
            const double den = 2.0 * (ab.x * ac.y - ab.y * ac.x);
            const double ab2 = glm::dot(ab, ab), ac2 = glm::dot(ac, ac);
            const glm::dvec2 o = a + glm::dvec2((ac.y * ab2 - ab.y * ac2) / den, (ab.x * ac2 - ac.x * ab2) / den);
            const double power = glm::dot(p - o, p - o) - glm::dot(a - o, a - o);
            if (best == k || power > bestPower) best = i, bestPower = power;
        }
        if (best == k) return cost;
        take((best + k - 1) % k, best, (best + 1) % k);
        poly.erase(poly.begin() + std::ptrdiff_t(best));
        stroke.erase(stroke.begin() + std::ptrdiff_t(best));
    }
    take(0, 1, 2);
    return {float(maxArea), float(std::sqrt(maxRadius2)), float(maxBorder)};
}

DelaunayRefinement refineByArea(const std::vector<glm::vec2>& points, int width, int height, float maxArea,
                                int maxRounds) {
    RefineRules rules;
    rules.maxArea = maxArea;
    rules.maxRounds = maxRounds;
    return refineMesh(points, width, height, rules);
}

DelaunayRefinement refineMesh(const std::vector<glm::vec2>& points, int width, int height, const RefineRules& rules) {
    if (width <= 0 || height <= 0) throw Error("refineByArea: empty frame");
    if (!(rules.maxArea > 0.f)) throw Error("refineByArea: maxArea must be > 0");
    if (!(rules.maxRadius >= 0.f) || !(rules.redundantFraction >= 0.f && rules.redundantFraction < 1.f))
        throw Error("refineByArea: maxRadius must be >= 0 and redundantFraction in [0, 1)");
    const float maxArea = rules.maxArea, maxRadius = rules.maxRadius;
    DelaunayRefinement result;
    const int n = int(points.size());
    // Vertices: the points, the guards, and room for a refinement that adds a tenth as many again.
    const float guardStep = std::max(1.f, std::sqrt(2.f * maxArea));
    SizedSubdiv subdiv(cv::Rect(-1, -1, width + 3, height + 3),
                       size_t(n) + size_t(n) / 10 + size_t(2.f * float(width + height) / guardStep) + 8);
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

    // Strokes are the vertices with an owner; corners and guards are not.
    const auto isStroke = [&](int v) { return v < int(owner.size()) && owner[size_t(v)] >= 0; };
    // The split test of one face (a, b, c) at (pa, pb, pc): its area (the paper), or, for a face of three
    // strokes when maxRadius is set, the radius of its circumcircle, which holds no stroke centre.
    const auto tooLarge = [&](int a, int b, int c) {
        const float area = triangleArea(pa, pb, pc);
        if (maxRadius <= 0.f || !isStroke(a) || !isStroke(b) || !isStroke(c)) return area > maxArea;
        const cv::Point2f ab = pb - pa, bc = pc - pb, ca = pa - pc;
        // R = |ab| |bc| |ca| / (4 area), compared squared; a flat face has no circle of its own.
        return area > 1e-6f && ab.dot(ab) * bc.dot(bc) * ca.dot(ca) > 16.f * area * area * maxRadius * maxRadius;
    };

    std::vector<int> leading;
    subdiv.getLeadingEdgeList(leading);
    std::vector<cv::Point2f> centroids;
    for (int e : leading) {
        int a, b, c;
        if (faceOf(e, a, b, c) && tooLarge(a, b, c)) centroids.push_back(steinerPoint(pa, pb, pc, width, height));
    }
    for (int round = 0; round < rules.maxRounds && !centroids.empty(); ++round) {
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
        bool stale = false;
        for (int v : fresh) {
            int e0 = 0;
            subdiv.getVertex(v, &e0);
            if (subdiv.edgeOrg(e0) != v) {
                stale = true;  // Subdiv2D's edge of v was flipped away by a later insertion of this round
                continue;
            }
            int e = e0;
            do {
                int a, b, c;
                if (faceOf(e, a, b, c) && tooLarge(a, b, c)) {
                    int ids[3] = {a, b, c};
                    std::sort(ids, ids + 3);
                    const uint64_t key = (uint64_t(ids[0]) << 42) | (uint64_t(ids[1]) << 21) | uint64_t(ids[2]);
                    if (seen.insert(key).second) centroids.push_back(steinerPoint(pa, pb, pc, width, height));
                }
                e = subdiv.getEdge(e, cv::Subdiv2D::NEXT_AROUND_ORG);
            } while (e != e0);
        }
        if (stale) {  // then look at every face
            centroids.clear();
            subdiv.getLeadingEdgeList(leading);
            for (int e : leading) {
                int a, b, c;
                if (faceOf(e, a, b, c) && tooLarge(a, b, c)) centroids.push_back(steinerPoint(pa, pb, pc, width, height));
            }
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

    // What removing each stroke alone would leave behind (the deletion that mirrors the split rule): it is
    // removable when every re-triangulated triangle of its cavity is within redundantFraction of the bound
    // that applies to it. A star's cavity has (ring size - 2) triangles, so one whose mean area already
    // exceeds what such triangles may have is skipped without the ear cutting.
    const float f = rules.redundantFraction;
    if (f > 0.f) {
        const float radiusBound = f * maxRadius, areaBound = f * f * maxArea;
        // A triangle of circumradius r has at most the equilateral's area, 3 sqrt(3) / 4 r².
        const double meanBound = maxRadius > 0.f ? std::max(1.2990381 * double(radiusBound) * double(radiusBound), double(areaBound))
                                                 : double(areaBound);
        result.removable.assign(size_t(n) + result.added.size(), 0);
        // One live edge out of each vertex (Subdiv2D's own per-vertex edge can go stale when an edge flip
        // moves that edge elsewhere), then around it.
        std::vector<int> outEdge(owner.size(), -1);
        for (int e : leading) {
            for (int d : {e, subdiv.symEdge(e)}) {
                const int o = subdiv.edgeOrg(d);
                if (o >= 0 && o < int(outEdge.size())) outEdge[size_t(o)] = d;
            }
        }
        std::vector<glm::vec2> ring;
        std::vector<char> ringIsStroke;
        for (int v = kFirstReal; v < int(owner.size()); ++v) {
            const int index = owner[size_t(v)];
            const int e0 = outEdge[size_t(v)];
            if (index < 0 || e0 < 0) continue;
            cv::Point2f org;
            subdiv.edgeOrg(e0, &org);
            ring.clear();
            ringIsStroke.clear();
            bool closed = true;
            int e = e0;
            do {
                cv::Point2f q;
                const int w = subdiv.edgeDst(e, &q);
                if (!isReal(w)) {
                    closed = false;  // on the hull: the outer vertices are not part of the mesh
                    break;
                }
                ring.push_back({q.x, q.y});
                ringIsStroke.push_back(isStroke(w));
                e = subdiv.getEdge(e, cv::Subdiv2D::NEXT_AROUND_ORG);
                if (subdiv.edgeOrg(e) != v) {
                    closed = false;
                    break;
                }
            } while (e != e0 && ring.size() < 64);
            if (!closed || e != e0 || ring.size() < 3) continue;
            double starArea = 0.0;
            for (size_t i = 0; i < ring.size(); ++i) {
                const glm::vec2 a = ring[i], b = ring[(i + 1) % ring.size()];
                starArea += double(a.x - org.x) * double(b.y - org.y) - double(a.y - org.y) * double(b.x - org.x);
            }
            if (0.5 * std::abs(starArea) / double(ring.size() - 2) > meanBound) continue;
            const RemovalCost cost = removalCost({org.x, org.y}, ring, ringIsStroke);
            const bool fits = maxRadius > 0.f ? cost.maxStrokeRadius <= radiusBound && cost.maxBorderArea <= areaBound
                                              : cost.maxArea <= areaBound;
            result.removable[size_t(index)] = fits;
        }
    }
    return result;
}

}  // namespace impasto
