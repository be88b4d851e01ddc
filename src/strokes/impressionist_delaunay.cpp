#include "strokes/impressionist_delaunay.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>
#include <utility>

#include <glm/vec2.hpp>
#include <glm/ext/vector_double2.hpp>
#include <glm/geometric.hpp>

#include "base/error.hpp"
#include "strokes/delaunay_mesh.hpp"
#include "strokes/parallel_tasks.hpp"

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

// A well-mixed 64-bit hash of v (splitmix64's finaliser).
uint64_t splitMix(uint64_t v) {
    v += 0x9E3779B97F4A7C15ull;
    v = (v ^ (v >> 30)) * 0xBF58476D1CE4E5B9ull;
    v = (v ^ (v >> 27)) * 0x94D049BB133111EBull;
    return v ^ (v >> 31);
}

// Z-order key on a 1/4 px lattice (16 bits per axis covers 16k px).
uint32_t mortonKey(glm::vec2 p) {
    const auto q = [](float v) { return uint32_t(std::clamp(v * 4.f, 0.f, 65535.f)); };
    return spreadBits(q(p.x)) | (spreadBits(q(p.y)) << 1);
}

float triangleArea(glm::vec2 a, glm::vec2 b, glm::vec2 c) {
    return 0.5f * std::abs((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
}

// Where a too-large triangle gets its new vertex. Triangle ([Shewchuk96], whose -a switch the paper used)
// inserts circumcentres: they fall far from every vertex, so refinement yields well-shaped triangles near
// the area bound instead of the crowded slivers repeated centroid splits make along the frame border.
// A near-degenerate triangle (circumcentre far away) falls back to its centroid.
glm::vec2 steinerPoint(glm::vec2 a, glm::vec2 b, glm::vec2 c, int width, int height) {
    const glm::vec2 centroid = (a + b + c) / 3.f;
    const double bx = b.x - a.x, by = b.y - a.y, cx = c.x - a.x, cy = c.y - a.y;
    const double d = 2.0 * (bx * cy - by * cx);
    if (std::abs(d) < 1e-9) return centroid;
    const double b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
    const glm::vec2 cc(float(a.x + (cy * b2 - by * c2) / d), float(a.y + (bx * c2 - cx * b2) / d));
    // Outside the frame: Ruppert-style, split the frame border instead (the circumcentre pulled onto it),
    // so the border gets its own vertices rather than slivers fanning out from the corners.
    const float far = 4.f * std::sqrt(float(b2 + c2));
    if (std::abs(cc.x - centroid.x) > far || std::abs(cc.y - centroid.y) > far) return centroid;
    return {std::clamp(cc.x, 0.f, float(width) - 1e-3f), std::clamp(cc.y, 0.f, float(height) - 1e-3f)};
}

double cross(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

}  // namespace

uint64_t insertionKey(int index, glm::vec2 point) {
    const int round = std::min(2, std::countr_zero(splitMix(uint64_t(index)) | (uint64_t(1) << 24)) / 3);
    return (uint64_t(2 - round) << 32) | mortonKey(point);
}

std::vector<int> insertionOrder(const std::vector<glm::vec2>& points) {
    // Least significant digit first, each pass stable: linear in the points; the indices start in
    // increasing order, so equal keys keep it.
    constexpr int kDigitBits = 12, kDigits = 3;  // 36 bits >= the keys' 2 + 32
    constexpr size_t kBuckets = size_t(1) << kDigitBits;
    const size_t n = points.size();
    std::vector<uint64_t> keys, keysTmp(n);
    std::vector<int> order, orderTmp(n);
    keys.reserve(n);
    order.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        keys.push_back(insertionKey(int(i), points[i]));
        order.push_back(int(i));
    }
    std::vector<size_t> start(kBuckets);
    for (int d = 0; d < kDigits; ++d) {
        const int shift = d * kDigitBits;
        std::fill(start.begin(), start.end(), 0);
        for (uint64_t k : keys) ++start[(k >> shift) & (kBuckets - 1)];
        size_t sum = 0;
        for (size_t& c : start) sum += std::exchange(c, sum);
        for (size_t i = 0; i < n; ++i) {
            const size_t at = start[(keys[i] >> shift) & (kBuckets - 1)]++;
            keysTmp[at] = keys[i];
            orderTmp[at] = order[i];
        }
        keys.swap(keysTmp);
        order.swap(orderTmp);
    }
    return order;
}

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

DelaunayRefinement refineMesh(const std::vector<glm::vec2>& points, int width, int height, const RefineRules& rules,
                              const std::function<void(const DelaunayRefinement&)>& beside) {
    return StrokeMesh(width, height).refine(points, {}, rules, beside);
}

StrokeMesh::StrokeMesh(int width, int height) : width_(width), height_(height) {
    if (width <= 0 || height <= 0) throw Error("refineByArea: empty frame");
}

DelaunayRefinement StrokeMesh::refine(const std::vector<glm::vec2>& points, const std::vector<int>& vertices,
                                      const RefineRules& rules,
                                      const std::function<void(const DelaunayRefinement&)>& beside) {
    if (!(rules.maxArea > 0.f)) throw Error("refineByArea: maxArea must be > 0");
    if (!(rules.maxRadius >= 0.f) || !(rules.redundantFraction >= 0.f && rules.redundantFraction < 1.f))
        throw Error("refineByArea: maxRadius must be >= 0 and redundantFraction in [0, 1)");
    if (!vertices.empty() && vertices.size() != points.size())
        throw Error("refineMesh: " + std::to_string(vertices.size()) + " vertices for " + std::to_string(points.size()) + " points");
    const int width = width_, height = height_;
    const float maxArea = rules.maxArea, maxRadius = rules.maxRadius;
    DelaunayRefinement result;
    const int n = int(points.size());
    result.vertex.assign(size_t(n), -1);
    const float guardStep = std::max(1.f, std::sqrt(2.f * maxArea));
    std::vector<int>& owner = owner_;
    // A point on a vertex of its own owns it; one on another point's site gets a zero-length edge to that
    // point, and one on a corner or guard no vertex (the closeness test cannot see it).
    const auto insertPoint = [&](int i) {
        const DelaunayMesh::Insertion ins = mesh_->insert(points[size_t(i)]);
        if (size_t(ins.vertex) >= owner.size()) owner.resize(size_t(ins.vertex) + 1, -1);
        if (!ins.existed) {
            owner[size_t(ins.vertex)] = i;
            result.vertex[size_t(i)] = ins.vertex;
        } else if (owner[size_t(ins.vertex)] >= 0) {
            result.edges.emplace_back(owner[size_t(ins.vertex)], i);
        }
    };
    bool fresh = !mesh_ || vertices.empty() || guardStep != guardStep_ || rules.latticePerPx != lattice_;
    // A vertex the last refine gave a point, still in the mesh (a caller's stale number is not).
    const auto stroke = [&](int v) { return v >= firstStroke_ && v < mesh_->vertexCount() && mesh_->hasVertex(v); };
    if (!fresh) {
        // The kept mesh pays where most centres move little (a still or slow camera: flips mend the few
        // edges that change). Past half a pixel a frame for the median centre, moving the mesh costs more
        // than making it afresh: centres slide past the guards along the sides, and a vertex held back
        // folds its moving neighbours over it in turn (bench/README.md has the figures).
        std::vector<float> step;
        step.reserve(size_t(n));
        for (int i = 0; i < n; ++i) {
            const int v = vertices[size_t(i)];
            if (stroke(v)) {
                const glm::vec2 d = points[size_t(i)] - mesh_->position(v);
                step.push_back(glm::dot(d, d));
            }
        }
        const auto middle = step.begin() + std::ptrdiff_t(step.size() / 2);
        std::nth_element(step.begin(), middle, step.end());
        fresh = step.empty() || *middle > kMostMedianStepPx * kMostMedianStepPx;
    }
    if (!fresh) {
        // The last frame's mesh: the strokes' vertices no point names go, the others move to their
        // points, and the points with none, or whose move the mesh refused, go in.
        DelaunayMesh& mesh = *mesh_;
        std::fill(owner.begin() + firstStroke_, owner.end(), -1);
        std::vector<int> pending;
        for (int i = 0; i < n; ++i) {
            const int v = vertices[size_t(i)];
            if (stroke(v) && owner[size_t(v)] < 0)
                owner[size_t(v)] = i;
            else
                pending.push_back(i);
        }
        std::vector<int> leaving(owner.size(), -1);
        for (int t = 0; t < mesh.triangleCount(); ++t)
            if (mesh.alive(t))
                for (int k = 0; k < 3; ++k) leaving[size_t(mesh.origin(3 * t + k))] = 3 * t + k;
        for (int v = firstStroke_; v < mesh.vertexCount(); ++v)
            if (mesh.hasVertex(v) && owner[size_t(v)] < 0) mesh.remove(v, leaving[size_t(v)]);
        std::vector<std::pair<int, glm::vec2>> moves;
        for (int v = firstStroke_; v < int(owner.size()); ++v) {
            const int i = owner[size_t(v)];
            if (i >= 0 && mesh.position(v) != points[size_t(i)]) moves.emplace_back(v, points[size_t(i)]);
        }
        // Motion the mesh cannot follow all the same (folds: a vertex held back folds its moving
        // neighbours over it in turn) holds back many; past an eighth of the moves, it is made afresh.
        const std::optional<std::vector<int>> held = mesh.move(moves, moves.size() / 8);
        if (held) {
            for (const int v : *held) {
                pending.push_back(owner[size_t(v)]);
                owner[size_t(v)] = -1;
                mesh.remove(v);
            }
            for (int v = firstStroke_; v < int(owner.size()); ++v)
                if (owner[size_t(v)] >= 0) result.vertex[size_t(owner[size_t(v)])] = v;
            // In Morton order, as the walks like them.
            std::sort(pending.begin(), pending.end(), [&](int a, int b) {
                const uint32_t ka = mortonKey(points[size_t(a)]), kb = mortonKey(points[size_t(b)]);
                return ka != kb ? ka < kb : a < b;
            });
            for (const int i : pending) insertPoint(i);
        } else {
            fresh = true;
        }
    }
    result.keptMesh = !fresh;
    if (fresh) {
        // Vertices: the points, the guards, and room for a refinement that adds a tenth as many again.
        mesh_.emplace(float(width), float(height),
                      size_t(n) + size_t(n) / 10 + size_t(2.f * float(width + height) / guardStep) + 8, rules.latticePerPx);
        guardStep_ = guardStep;
        lattice_ = rules.latticePerPx;
        owner.assign(DelaunayMesh::kCorners, -1);
        owner.reserve(size_t(n) + size_t(n) / 10);
        // §3.C: the corners make the triangulation cover the whole frame even when the flow pulled the
        // strokes away from its border; the mesh starts from them. Guard vertices along the sides, a
        // stroke spacing apart, keep the triangles along the frame small, so that a strip between a side
        // and the strokes is split by the area test into pieces a stroke's size, not into long fans from
        // the corners. Like the corners they are not strokes.
        const auto guardSide = [&](glm::vec2 from, glm::vec2 to) {
            const int steps = std::max(1, int(std::ceil(glm::distance(from, to) / guardStep)));
            for (int k = 1; k < steps; ++k)
                if (!mesh_->insert(from + (to - from) * (float(k) / float(steps))).existed) owner.push_back(-1);
        };
        const glm::vec2 c00{0.f, 0.f}, c10{float(width), 0.f}, c11{float(width), float(height)}, c01{0.f, float(height)};
        guardSide(c00, c10);
        guardSide(c10, c11);
        guardSide(c11, c01);
        guardSide(c01, c00);
        firstStroke_ = mesh_->vertexCount();
        // Insertion order: a biased randomised order (after Amenta, Choi, Rote 2003) of three rounds, 1/64,
        // 7/64 and 7/8 of the points by a hash of their index, each in Morton order. Morton order alone
        // keeps the walks short but grows the mesh from one corner, so each point lands in the long
        // triangles between that front and the far sides and takes ~10 flips (1.2 G instructions a frame
        // at 200k strokes); the sparse rounds first make a scaffold a few strokes apart, and the mesh
        // costs 0.85 G. Full BRIO (rounds doubling) saves no more and loses the memory locality of few rounds.
        for (const int i : insertionOrder(points)) insertPoint(i);
    }
    DelaunayMesh& mesh = *mesh_;

    // Strokes are the vertices with an owner; corners and guards are not.
    const auto isStroke = [&](int v) { return owner[size_t(v)] >= 0; };
    // The split test of triangle t: its area (the paper), or, for a face of three strokes when maxRadius
    // is set, the radius of its circumcircle, which holds no stroke centre. If so, its Steiner point.
    const auto split = [&](int t, std::vector<glm::vec2>& out) {
        // From its lowest corner (by y, then x): the float arithmetic below then gives a triangle the same
        // result however a mesh happens to number its corners.
        int a = mesh.origin(3 * t), b = mesh.origin(3 * t + 1), c = mesh.origin(3 * t + 2);
        glm::vec2 pa = mesh.site(a), pb = mesh.site(b), pc = mesh.site(c);
        const auto lower = [](glm::vec2 u, glm::vec2 v) { return u.y < v.y || (u.y == v.y && u.x < v.x); };
        if (lower(pb, pa) && !lower(pc, pb)) {
            std::tie(a, b, c) = std::tuple(b, c, a);
            std::tie(pa, pb, pc) = std::tuple(pb, pc, pa);
        } else if (lower(pc, pa) && lower(pc, pb)) {
            std::tie(a, b, c) = std::tuple(c, a, b);
            std::tie(pa, pb, pc) = std::tuple(pc, pa, pb);
        }
        const float area = triangleArea(pa, pb, pc);
        bool large;
        if (maxRadius <= 0.f || !isStroke(a) || !isStroke(b) || !isStroke(c)) {
            large = area > maxArea;
        } else {
            const glm::vec2 ab = pb - pa, bc = pc - pb, ca = pa - pc;
            // R = |ab| |bc| |ca| / (4 area), compared squared; a flat face has no circle of its own.
            large = area > 1e-6f &&
                    glm::dot(ab, ab) * glm::dot(bc, bc) * glm::dot(ca, ca) > 16.f * area * area * maxRadius * maxRadius;
        }
        if (large) out.push_back(steinerPoint(pa, pb, pc, width, height));
    };

    std::vector<glm::vec2> steiner;
    std::vector<int> touched;  // the triangles made or changed this frame, for the removable flags
    constexpr int kTrianglesPerTask = 16384;  // the passes over every triangle split in chunks of this many
    {
        // The triangles to test: all of a fresh mesh; of a kept one, those that changed since the last
        // frame's refinement left none too large (up to its maxRounds), in triangle order. Each test on
        // its own, over the cores, each task's points joined in task order: the same list as one pass.
        touched = mesh.takeChanged();
        std::vector<int> candidates;
        if (fresh) {
            candidates.resize(size_t(mesh.triangleCount()));
            std::iota(candidates.begin(), candidates.end(), 0);
        } else {
            std::vector<char> changed(size_t(mesh.triangleCount()), 0);
            for (const int t : touched) changed[size_t(t)] = 1;
            candidates.reserve(touched.size());
            for (int t = 0; t < mesh.triangleCount(); ++t)
                if (changed[size_t(t)] && mesh.alive(t)) candidates.push_back(t);
        }
        const int count = int(candidates.size());
        const size_t tasks = size_t((count + kTrianglesPerTask - 1) / kTrianglesPerTask);
        std::vector<std::vector<glm::vec2>> found(tasks);
        forEachTask(tasks, workerCount(size_t(count), kTrianglesPerTask), [&](size_t task) {
            // Filled apart and stored once (forEachTask).
            std::vector<glm::vec2> points;
            const int end = std::min(count, int(task + 1) * kTrianglesPerTask);
            for (int k = int(task) * kTrianglesPerTask; k < end; ++k) split(candidates[size_t(k)], points);
            found[task] = std::move(points);
        });
        for (const std::vector<glm::vec2>& f : found) steiner.insert(steiner.end(), f.begin(), f.end());
    }
    for (int round = 0; round < rules.maxRounds && !steiner.empty(); ++round) {
        ++result.rounds;
        // In Morton order (ties by position): the walks stay short, and of two Steiner points on one
        // lattice site the same one goes in however the mesh numbers its triangles.
        std::sort(steiner.begin(), steiner.end(), [](glm::vec2 a, glm::vec2 b) {
            const uint32_t ka = mortonKey(a), kb = mortonKey(b);
            return ka != kb ? ka < kb : a.y != b.y ? a.y < b.y : a.x < b.x;
        });
        for (const glm::vec2& p : steiner) {
            const DelaunayMesh::Insertion ins = mesh.insert(p);
            if (ins.existed) continue;
            if (size_t(ins.vertex) >= owner.size()) owner.resize(size_t(ins.vertex) + 1, -1);
            owner[size_t(ins.vertex)] = n + int(result.added.size());
            result.vertex.push_back(ins.vertex);
            result.added.push_back(p);
        }
        // Only triangles this round made can be new, and each has one of its vertices as a corner.
        steiner.clear();
        const std::vector<int> changed = mesh.takeChanged();
        for (int t : changed) split(t, steiner);
        touched.insert(touched.end(), changed.begin(), changed.end());
    }

    // The edge list for the closeness test: each triangle's edges between two strokes, in triangle order.
    // Interior edges come twice; the second visit finds the pair already resolved. Chunks of triangles
    // over the cores, joined in chunk order: the same list as one pass. Beside them, one out edge of each
    // vertex for the stars below: the last half-edge leaving it, as one pass in half-edge order leaves it.
    const float f = rules.redundantFraction;
    const int triangles = mesh.triangleCount();
    std::vector<int> outEdge;
    {
        const size_t chunks = size_t((triangles + kTrianglesPerTask - 1) / kTrianglesPerTask);
        std::vector<std::vector<std::pair<int, int>>> found(chunks);
        forEachTask(chunks + 1, workerCount(size_t(triangles), kTrianglesPerTask) + 1, [&](size_t task) {
            if (task == 0) {
                if (f <= 0.f) return;
                std::vector<int> out(owner.size(), -1);
                int* const o = out.data();
                for (int h = 0, end = 3 * triangles; h < end; ++h)
                    if (const int v = mesh.origin(h); v >= 0) o[v] = h;  // a free slot's origins are -1
                outEdge = std::move(out);
                return;
            }
            const int first = int(task - 1) * kTrianglesPerTask, end = std::min(triangles, first + kTrianglesPerTask);
            std::vector<std::pair<int, int>>& out = found[task - 1];
            out.resize(3 * size_t(end - first));
            std::pair<int, int>* w = out.data();
            const int* const own = owner.data();
            for (int t = first; t < end; ++t) {
                const int h = 3 * t;
                if (!mesh.alive(t)) continue;
                const int o[3] = {own[mesh.origin(h)], own[mesh.origin(h + 1)], own[mesh.origin(h + 2)]};
                for (int i = 0; i < 3; ++i) {
                    const int oa = o[i], ob = o[i == 2 ? 0 : i + 1];
                    if (oa >= 0 && ob >= 0) *w++ = {oa, ob};
                }
            }
            out.resize(size_t(w - out.data()));
        });
        size_t total = result.edges.size();
        for (const auto& e : found) total += e.size();
        result.edges.reserve(total);
        for (const auto& e : found) result.edges.insert(result.edges.end(), e.begin(), e.end());
    }

    // What removing each stroke alone would leave behind (the deletion that mirrors the split rule): it is
    // removable when every re-triangulated triangle of its cavity is within redundantFraction of the bound
    // that applies to it. A star's cavity has (ring size - 2) triangles, so one whose mean area already
    // exceeds what such triangles may have is skipped without the ear cutting.
    if (f <= 0.f) {
        if (beside) beside(result);
        return result;
    }
    {
        const float radiusBound = f * maxRadius, areaBound = f * f * maxArea;
        // A triangle of circumradius r has at most the equilateral's area, 3 sqrt(3) / 4 r².
        const double meanBound = maxRadius > 0.f ? std::max(1.2990381 * double(radiusBound) * double(radiusBound), double(areaBound))
                                                 : double(areaBound);
        result.removable.assign(size_t(n) + result.added.size(), 0);
        // A flag depends on the vertex's own star only: a kept mesh works it out again for the corners of
        // the triangles that changed (a moved vertex changes all of its own) and keeps the rest.
        const int vertexCount = int(owner.size());
        std::vector<char> dirty(size_t(vertexCount), fresh ? 1 : 0);
        if (!fresh)
            for (const int t : touched)
                if (mesh.alive(t))
                    for (int k = 0; k < 3; ++k) dirty[size_t(mesh.origin(3 * t + k))] = 1;
        removable_.resize(size_t(vertexCount), 0);
        // Each vertex alone, over the cores. `beside` first, as one more task, which reads nothing the
        // flags' tasks write.
        constexpr int kVerticesPerTask = 8192;
        const size_t chunks = size_t((vertexCount + kVerticesPerTask - 1) / kVerticesPerTask), first = beside ? 1 : 0;
        forEachTask(first + chunks, workerCount(size_t(vertexCount), kVerticesPerTask) + first, [&](size_t task) {
            if (task < first) {
                beside(result);
                return;
            }
            const int chunk = int(task - first);
            std::vector<glm::vec2> ring;
            std::vector<char> ringIsStroke;
            const int end = std::min(vertexCount, (chunk + 1) * kVerticesPerTask);
            const auto removableStar = [&](int v) {
                const int e0 = outEdge[size_t(v)];
                if (e0 < 0) return false;
                const glm::vec2 org = mesh.site(v);
                ring.clear();
                ringIsStroke.clear();
                // Around v, neighbour by neighbour; a vertex on the frame's sides has an open star.
                int e = e0;
                do {
                    const int w = mesh.origin(DelaunayMesh::next(e));
                    ring.push_back(mesh.site(w));
                    ringIsStroke.push_back(isStroke(w));
                    e = mesh.twin(DelaunayMesh::prev(e));
                    if (e < 0) return false;
                } while (e != e0 && ring.size() < 64);
                if (e != e0 || ring.size() < 3) return false;
                double starArea = 0.0;
                glm::dvec2 a(ring[0] - org);
                for (size_t i = 0; i < ring.size(); ++i) {
                    const glm::dvec2 b(ring[i + 1 == ring.size() ? 0 : i + 1] - org);
                    starArea += a.x * b.y - a.y * b.x;
                    a = b;
                }
                if (0.5 * std::abs(starArea) / double(ring.size() - 2) > meanBound) return false;
                const RemovalCost cost = removalCost({org.x, org.y}, ring, ringIsStroke);
                return maxRadius > 0.f ? cost.maxStrokeRadius <= radiusBound && cost.maxBorderArea <= areaBound
                                       : cost.maxArea <= areaBound;
            };
            for (int v = std::max(DelaunayMesh::kCorners, chunk * kVerticesPerTask); v < end; ++v) {
                const int index = owner[size_t(v)];
                if (index < 0) continue;
                if (dirty[size_t(v)]) removable_[size_t(v)] = removableStar(v);
                result.removable[size_t(index)] = removable_[size_t(v)];
            }
        });
    }
    return result;
}

}  // namespace impasto
