// The mesh warp: anchors moved in the Delaunay triangulation of the matches (see anchor_warp.hpp).
#include "strokes/anchor_warp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "strokes/delaunay_mesh.hpp"
#include "strokes/warp_detail.hpp"

namespace impasto {

using warp_detail::anchorChunks;
using warp_detail::forEachAnchorChunk;
using warp_detail::warpWithoutTriangles;

namespace {

// Anchors below this count are warped in the mesh on the calling thread alone (it costs far less per
// anchor than the nearest matches).
constexpr size_t kAnchorsPerMeshThread = 16384;

// The Delaunay triangulation of the previous frame's matches inside a box around them and the anchors
// (DelaunayMesh triangulates a rectangle), with a ring of vertices on the box's sides: its corners and
// kRingSegments - 1 points between each two. The ring moves as the nearest-matches rule moves a point
// there (`edgeWarp`, all of the ring's points at once), so the mesh's piecewise-affine map covers the whole box: inside the matches'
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
        std::vector<glm::vec2> ring;
        for (int c = 0; c < DelaunayMesh::kCorners; ++c) ring.push_back(mesh_->position(c) + origin_);
        for (int side = 0; side < 4; ++side)
            for (int i = 1; i < kRingSegments; ++i) {
                const glm::vec2 from = mesh_->position(side), to = mesh_->position((side + 1) % 4);
                const glm::vec2 q = from + (to - from) * (float(i) / float(kRingSegments));
                if (!mesh_->insert(q).existed) ring.push_back(q + origin_);
            }
        const std::vector<glm::vec2> ringMoved = edgeWarp(ring);
        for (size_t i = 0; i < ring.size(); ++i) add(ring[i], ringMoved[i]);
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

// The mesh of warpAnchors, its ring moved by the nearest matches (the ring's vertices are no anchors:
// their counts are not kept).
MatchMesh meshFor(const std::vector<glm::vec2>& anchors, const FeatureMatches& m, const WarpParams& params) {
    return MatchMesh(m, anchors, params.degenerateAreaFraction, [&](const std::vector<glm::vec2>& ring) {
        WarpStats ringStats;
        return warpByNearestMatches(ring, m, &ringStats, params);
    });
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
        int hint = -1, inMesh = 0;  // counted apart and stored once (forEachTask)
        for (size_t i = begin; i < end; ++i)
            if (const auto q = mesh.warp(anchors[i], hint)) {
                out[i] = *q;
                moved[i] = 1;
                ++inMesh;
            }
        chunkInMesh[chunk] = inMesh;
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
