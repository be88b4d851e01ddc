#include "strokes/delaunay_mesh.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "base/error.hpp"

namespace impasto {

namespace {

// (b - a) x (c - a): > 0 when a b c turn left (y up), 0 when collinear. Exact: lattice coordinates are
// at most 2^30, so each product is at most 2^60.
int64_t orient(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t cx, int64_t cy) {
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

// True when d lies strictly inside the circle through the positively oriented a b c. Exact: the lifted
// terms and their cofactors are at most 2^61, so the sum of the three products stays below 2^124. (A
// floating-point filter in front saves too few of the mesh's instructions to be worth its subtlety.)
bool inCircle(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t cx, int64_t cy, int64_t dx, int64_t dy) {
    using I = __int128;
    const int64_t adx = ax - dx, ady = ay - dy, bdx = bx - dx, bdy = by - dy, cdx = cx - dx, cdy = cy - dy;
    const I alift = I(adx) * adx + I(ady) * ady;
    const I blift = I(bdx) * bdx + I(bdy) * bdy;
    const I clift = I(cdx) * cdx + I(cdy) * cdy;
    const I det = alift * I(bdx * cdy - cdx * bdy) + blift * I(cdx * ady - adx * cdy) + clift * I(adx * bdy - bdx * ady);
    return det > 0;
}

}  // namespace

DelaunayMesh::DelaunayMesh(float width, float height, size_t vertices) {
    if (!(width > 0.f && height > 0.f && width <= kMaxSidePx && height <= kMaxSidePx))
        throw Error("delaunay: the rectangle must be between 0 and " + std::to_string(int(kMaxSidePx)) +
                    " px a side, not " + std::to_string(width) + " x " + std::to_string(height));
    width_ = std::llround(double(width) * kLatticePerPx);
    height_ = std::llround(double(height) * kLatticePerPx);
    const size_t v = vertices + kCorners;
    position_.reserve(v);
    site_.reserve(v);
    corner_.reserve(6 * v);  // a triangulation of V vertices has < 2 V triangles
    twin_.reserve(6 * v);
    stamp_.reserve(2 * v);
    for (glm::vec2 c : {glm::vec2(0.f, 0.f), glm::vec2(width, 0.f), glm::vec2(width, height), glm::vec2(0.f, height)}) {
        position_.push_back(c);
        site_.push_back(siteOf(c));
    }
    setTriangle(addTriangle(), 0, 1, 2);
    setTriangle(addTriangle(), 0, 2, 3);
    link(2, 3);  // the diagonal 2 -> 0 and 0 -> 2
}

int DelaunayMesh::addTriangle() {
    const int t = triangleCount();
    corner_.insert(corner_.end(), 3, -1);
    twin_.insert(twin_.end(), 3, -1);
    stamp_.push_back(0);
    return t;
}

void DelaunayMesh::setTriangle(int t, int a, int b, int c) {
    const size_t h = 3 * size_t(t);
    corner_[h] = a;
    corner_[h + 1] = b;
    corner_[h + 2] = c;
    twin_[h] = twin_[h + 1] = twin_[h + 2] = -1;
    touch(t);
}

void DelaunayMesh::touch(int t) {
    if (stamp_[size_t(t)] == epoch_) return;
    stamp_[size_t(t)] = epoch_;
    changed_.push_back(t);
}

void DelaunayMesh::link(int a, int b) {
    if (a >= 0) twin_[size_t(a)] = b;
    if (b >= 0) twin_[size_t(b)] = a;
}

std::vector<int> DelaunayMesh::takeChanged() {
    std::vector<int> out = std::move(changed_);
    changed_.clear();
    ++epoch_;
    return out;
}

DelaunayMesh::Site DelaunayMesh::siteOf(glm::vec2 p) {
    return {std::llround(double(p.x) * kLatticePerPx), std::llround(double(p.y) * kLatticePerPx)};
}

bool DelaunayMesh::holds(Site p) const { return p.x >= 0 && p.y >= 0 && p.x <= width_ && p.y <= height_; }

int DelaunayMesh::triangleAt(glm::vec2 p, int start) const {
    // Far outside (or not finite): no lattice site to round to.
    if (!(p.x >= 0.f && p.y >= 0.f && p.x <= kMaxSidePx && p.y <= kMaxSidePx)) return -1;
    const Site s = siteOf(p);
    if (!holds(s)) return -1;
    return locate(s, start >= 0 && start < triangleCount() ? start : 0);
}

int DelaunayMesh::locate(Site p, int start) const {
    // A visibility walk: cross any edge with p on its far side. In a Delaunay triangulation it always
    // arrives (Edelsbrunner 1990); the entry edge is not tested again, so no step goes back.
    int t = start, entered = -1;
    const int limit = 4 * triangleCount() + 16;
    for (int step = 0; step < limit; ++step) {
        int across = -1;
        for (int i = 0; i < 3; ++i) {
            const int h = 3 * t + i;
            if (h == entered) continue;
            const Site a = site_[size_t(corner_[size_t(h)])], b = site_[size_t(corner_[size_t(next(h))])];
            if (orient(a.x, a.y, b.x, b.y, p.x, p.y) < 0) {
                across = h;
                break;
            }
        }
        if (across < 0) return t;
        entered = twin_[size_t(across)];
        if (entered < 0) break;  // beyond the rectangle: cannot happen for a point inside it
        t = entered / 3;
    }
    // Never expected; a plain scan keeps a bug here from becoming a wrong mesh.
    for (int u = 0; u < triangleCount(); ++u) {
        bool inside = true;
        for (int i = 0; i < 3 && inside; ++i) {
            const Site a = site_[size_t(corner_[size_t(3 * u + i)])], b = site_[size_t(corner_[size_t(next(3 * u + i))])];
            inside = orient(a.x, a.y, b.x, b.y, p.x, p.y) >= 0;
        }
        if (inside) return u;
    }
    throw Error("delaunay: no triangle holds the point (the mesh is broken)");
}

DelaunayMesh::Insertion DelaunayMesh::insert(glm::vec2 p) {
    const Site s = siteOf(p);
    if (!holds(s))
        throw Error("delaunay: point (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ") lies outside the frame");
    const int t = locate(s, last_);
    last_ = t;
    int onEdge = -1;
    for (int i = 0; i < 3; ++i) {
        const int h = 3 * t + i, v = corner_[size_t(h)];
        const Site a = site_[size_t(v)], b = site_[size_t(corner_[size_t(next(h))])];
        if (a.x == s.x && a.y == s.y) return {v, true};
        if (orient(a.x, a.y, b.x, b.y, s.x, s.y) == 0) onEdge = h;
    }
    const int v = vertexCount();
    position_.push_back(p);
    site_.push_back(s);

    if (onEdge < 0) {
        // Inside t = (a, b, c): three triangles around p.
        const int h = 3 * t;
        const int a = corner_[size_t(h)], b = corner_[size_t(h + 1)], c = corner_[size_t(h + 2)];
        const int oab = twin_[size_t(h)], obc = twin_[size_t(h + 1)], oca = twin_[size_t(h + 2)];
        const int t1 = addTriangle(), t2 = addTriangle();
        setTriangle(t, a, b, v);
        setTriangle(t1, b, c, v);
        setTriangle(t2, c, a, v);
        link(3 * t, oab);
        link(3 * t1, obc);
        link(3 * t2, oca);
        link(3 * t + 1, 3 * t1 + 2);
        link(3 * t + 2, 3 * t2 + 1);
        link(3 * t1 + 1, 3 * t2 + 2);
        legalize(3 * t);
        legalize(3 * t1);
        legalize(3 * t2);
        return {v, false};
    }

    // On the edge a -> b of t = (a, b, c), and of u = (b, a, d) across it unless it is the boundary:
    // each split in two at p.
    const int h = onEdge, o = twin_[size_t(h)];
    const int a = corner_[size_t(h)], b = corner_[size_t(next(h))], c = corner_[size_t(prev(h))];
    const int obc = twin_[size_t(next(h))], oca = twin_[size_t(prev(h))];
    const int t2 = addTriangle();
    setTriangle(t, a, v, c);
    setTriangle(t2, v, b, c);
    link(3 * t + 2, oca);
    link(3 * t2 + 1, obc);
    link(3 * t2 + 2, 3 * t + 1);
    if (o >= 0) {
        const int u = o / 3, d = corner_[size_t(prev(o))];
        const int oad = twin_[size_t(next(o))], odb = twin_[size_t(prev(o))];
        const int u2 = addTriangle();
        setTriangle(u, b, v, d);
        setTriangle(u2, v, a, d);
        link(3 * u, 3 * t2);
        link(3 * u + 2, odb);
        link(3 * u2, 3 * t);
        link(3 * u2 + 1, oad);
        link(3 * u2 + 2, 3 * u + 1);
        legalize(3 * u + 2);
        legalize(3 * u2 + 1);
    }
    legalize(3 * t + 2);
    legalize(3 * t2 + 1);
    return {v, false};
}

void DelaunayMesh::legalize(int halfEdge) {
    // Lawson's flips around a new point p: `halfEdge` lies opposite p in its triangle. Its edge is
    // flipped when the vertex across it falls inside the triangle's circumcircle, and then the two
    // edges that newly face p are checked in turn.
    flips_.clear();
    flips_.push_back(halfEdge);
    while (!flips_.empty()) {
        const int a = flips_.back();
        flips_.pop_back();
        const int b = twin_[size_t(a)];
        if (b < 0) continue;
        const int ar = prev(a), al = next(a), bl = prev(b), br = next(b);
        const int p0 = corner_[size_t(ar)], pr = corner_[size_t(a)], pl = corner_[size_t(al)], p1 = corner_[size_t(bl)];
        const Site s0 = site_[size_t(p0)], sr = site_[size_t(pr)], sl = site_[size_t(pl)], s1 = site_[size_t(p1)];
        if (!inCircle(s0.x, s0.y, sr.x, sr.y, sl.x, sl.y, s1.x, s1.y)) continue;
        // (pr, pl, p0) and (pl, pr, p1) become (p1, pl, p0) and (p0, pr, p1).
        corner_[size_t(a)] = p1;
        corner_[size_t(b)] = p0;
        const int hbl = twin_[size_t(bl)], har = twin_[size_t(ar)];
        link(a, hbl);
        link(b, har);
        link(ar, bl);
        touch(a / 3);
        touch(b / 3);
        flips_.push_back(a);
        flips_.push_back(br);
    }
}

}  // namespace impasto
