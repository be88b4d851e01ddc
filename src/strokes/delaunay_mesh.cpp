#include "strokes/delaunay_mesh.hpp"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "base/error.hpp"

namespace impasto {

namespace {

// (b - a) x (c - a): > 0 when a b c turn left (y up), 0 when collinear. Exact: lattice coordinates are
// at most 2^30, so each product is at most 2^60.
int64_t orient(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t cx, int64_t cy) {
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
}

// inCircle's answer for cocircular points, kept out of line: the exact test inlines into the flips.
[[gnu::noinline]] bool cocircularInside(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t cx, int64_t cy, int64_t dx,
                                        int64_t dy) {
    // Cocircular: decided as if each point's lift x² + y² were raised by eps^rank, its rank by (y, x)
    // (simulation of simplicity, Edelsbrunner and Mücke 1990). The first point in that order decides:
    // d raised lies outside the circle; a corner raised lifts the plane through the corners above d
    // where d lies on that corner's side of the opposite edge. So the mesh of a point set is one
    // triangulation, whatever order its points came in (the stroke grid is all cocircular quads); no
    // three of four cocircular points are collinear, so the deciding orientation is never 0.
    const auto before = [](int64_t py, int64_t px, int64_t qy, int64_t qx) { return py < qy || (py == qy && px < qx); };
    if (before(dy, dx, ay, ax) && before(dy, dx, by, bx) && before(dy, dx, cy, cx)) return false;
    if (before(ay, ax, by, bx) && before(ay, ax, cy, cx)) return orient(dx, dy, bx, by, cx, cy) > 0;
    if (before(by, bx, cy, cx)) return orient(ax, ay, dx, dy, cx, cy) > 0;
    return orient(ax, ay, bx, by, dx, dy) > 0;
}

// True when d lies strictly inside the circle through the positively oriented a b c. Exact: coordinates
// differ by at most 2^30, so the lifted terms and the cofactors fit 64 bits (at most 2^61) and each of
// the three products, taken 64 x 64 -> 128 bits, is at most 2^122. (A floating-point filter in front
// would decide most of the impressionist mesh's tests, all but the stroke grid's cocircular quads, which
// are exactly 0, yet it costs more than the three products it spares: bench/README.md.)
[[gnu::always_inline]] inline bool inCircle(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t cx, int64_t cy, int64_t dx,
                                             int64_t dy) {
    using I = __int128;
    const int64_t adx = ax - dx, ady = ay - dy, bdx = bx - dx, bdy = by - dy, cdx = cx - dx, cdy = cy - dy;
    const int64_t alift = adx * adx + ady * ady, blift = bdx * bdx + bdy * bdy, clift = cdx * cdx + cdy * cdy;
    const I det = I(alift) * (bdx * cdy - cdx * bdy) + I(blift) * (cdx * ady - adx * cdy) + I(clift) * (adx * bdy - bdx * ady);
    if (det != 0) return det > 0;
    return cocircularInside(ax, ay, bx, by, cx, cy, dx, dy);
}

// inCircle, decided in doubles where that is sure (after Shewchuk 1997, whose error bound for the
// in-circle determinant from exact differences is (10 + 96 eps) eps times its permanent): the moves'
// flips test edges whose points have drifted off the stroke grid, so few tests are close enough to 0 to
// need the exact products, which insertions into the grid's cocircular quads always do.
bool inCircleFiltered(int64_t ax, int64_t ay, int64_t bx, int64_t by, int64_t cx, int64_t cy, int64_t dx, int64_t dy) {
    const double adx = double(ax - dx), ady = double(ay - dy), bdx = double(bx - dx), bdy = double(by - dy),
                 cdx = double(cx - dx), cdy = double(cy - dy);
    const double alift = adx * adx + ady * ady, blift = bdx * bdx + bdy * bdy, clift = cdx * cdx + cdy * cdy;
    const double bc = bdx * cdy - cdx * bdy, ca = cdx * ady - adx * cdy, ab = adx * bdy - bdx * ady;
    const double det = alift * bc + blift * ca + clift * ab;
    const double permanent = (std::abs(bdx * cdy) + std::abs(cdx * bdy)) * alift + (std::abs(cdx * ady) + std::abs(adx * cdy)) * blift +
                             (std::abs(adx * bdy) + std::abs(bdx * ady)) * clift;
    constexpr double kEps = 0x1p-53, kBound = (10.0 + 96.0 * kEps) * kEps;
    if (det > kBound * permanent) return true;
    if (-det > kBound * permanent) return false;
    return inCircle(ax, ay, bx, by, cx, cy, dx, dy);
}

}  // namespace

DelaunayMesh::DelaunayMesh(float width, float height, size_t vertices, float latticePerPx)
    : lattice_(latticePerPx), pxPerSite_(1.0 / double(latticePerPx)) {
    if (!(width > 0.f && height > 0.f && width <= kMaxSidePx && height <= kMaxSidePx))
        throw Error("delaunay: the rectangle must be between 0 and " + std::to_string(int(kMaxSidePx)) +
                    " px a side, not " + std::to_string(width) + " x " + std::to_string(height));
    int exponent = 0;
    if (!(latticePerPx >= 1.f && latticePerPx <= kLatticePerPx && std::frexp(latticePerPx, &exponent) == 0.5f))
        throw Error("delaunay: the lattice must be a power of two from 1 to 65536 sites a pixel, not " +
                    std::to_string(latticePerPx));
    width_ = std::llround(double(width) * lattice_);
    height_ = std::llround(double(height) * lattice_);
    const size_t v = vertices + kCorners;
    position_.reserve(v);
    site_.reserve(v);
    half_.resize(6 * v);  // a triangulation of V vertices has < 2 V triangles
    stamp_.resize(2 * v);
    for (glm::vec2 c : {glm::vec2(0.f, 0.f), glm::vec2(width, 0.f), glm::vec2(width, height), glm::vec2(0.f, height)}) {
        position_.push_back(c);
        site_.push_back(*siteOf(c));
    }
    addTriangle(0, 1, 2);
    addTriangle(0, 2, 3);
    link(2, 3);  // the diagonal 2 -> 0 and 0 -> 2
}

int DelaunayMesh::addTriangle(int a, int b, int c) {
    if (!freeTriangles_.empty()) {
        const int t = freeTriangles_.back();
        freeTriangles_.pop_back();
        setTriangle(t, a, b, c);
        return t;
    }
    const int t = triangles_++;
    if (size_t(triangles_) > stamp_.size()) grow();
    HalfEdge* const e = &half_[3 * size_t(t)];
    e[0] = {a, -1};
    e[1] = {b, -1};
    e[2] = {c, -1};
    stamp_[size_t(t)] = epoch_;  // a slot never used before: its stamp is unset
    changed_.push_back(t);
    return t;
}

void DelaunayMesh::freeTriangle(int t) {
    HalfEdge* const e = &half_[3 * size_t(t)];
    e[0] = e[1] = e[2] = {-1, -1};
    freeTriangles_.push_back(t);
}

void DelaunayMesh::grow() {
    stamp_.resize(2 * stamp_.size() + 2);
    half_.resize(3 * stamp_.size());
}

void DelaunayMesh::setTriangle(int t, int a, int b, int c) {
    HalfEdge* const e = &half_[3 * size_t(t)];
    e[0] = {a, -1};
    e[1] = {b, -1};
    e[2] = {c, -1};
    touch(t);
}

void DelaunayMesh::touch(int t) {
    if (stamp_[size_t(t)] == epoch_) return;
    stamp_[size_t(t)] = epoch_;
    changed_.push_back(t);
}

void DelaunayMesh::link(int a, int b) {
    if (a >= 0) half_[size_t(a)].twin = b;
    if (b >= 0) half_[size_t(b)].twin = a;
}

std::vector<int> DelaunayMesh::takeChanged() {
    std::vector<int> out = std::move(changed_);
    changed_.clear();
    ++epoch_;
    return out;
}

std::optional<DelaunayMesh::Site> DelaunayMesh::siteOf(glm::vec2 p) const {
    // A float times a power of two up to 2^16 is exact in a double, and so is its sum with 0.5 as far
    // out as the rectangle reaches, so truncating that sum rounds as std::llround does; the site x
    // rounds to lies in [0, width_] exactly when x lies in (-0.5, width_ + 0.5).
    const double x = double(p.x) * lattice_, y = double(p.y) * lattice_;
    if (!(x > -0.5 && y > -0.5 && x < double(width_) + 0.5 && y < double(height_) + 0.5)) return std::nullopt;
    return Site{int32_t(x + 0.5), int32_t(y + 0.5)};
}

int DelaunayMesh::triangleAt(glm::vec2 p, int start) const {
    if (!(p.x >= 0.f && p.y >= 0.f)) return -1;  // left of or above the frame, by however little
    const std::optional<Site> s = siteOf(p);
    if (!s) return -1;
    return locate(*s, start >= 0 && start < triangleCount() && alive(start) ? start : last_);
}

int DelaunayMesh::locate(Site p, int start) const {
    // A visibility walk: cross any edge with p on its far side. In a Delaunay triangulation it always
    // arrives (Edelsbrunner 1990); the entry edge is not tested again, so no step goes back.
    int t = start, entered = -1;
    const int limit = 4 * triangleCount() + 16;
    for (int step = 0; step < limit; ++step) {
        const int h = 3 * t;
        const Site c[3] = {site_[size_t(origin(h))], site_[size_t(origin(h + 1))], site_[size_t(origin(h + 2))]};
        int across = -1;
        for (int i = 0; i < 3; ++i) {
            if (h + i == entered) continue;
            const Site a = c[i], b = c[i == 2 ? 0 : i + 1];
            if (orient(a.x, a.y, b.x, b.y, p.x, p.y) < 0) {
                across = h + i;
                break;
            }
        }
        if (across < 0) return t;
        entered = twin(across);
        if (entered < 0) break;  // beyond the rectangle: cannot happen for a point inside it
        t = triangleOf(entered);
    }
    // Never expected; a plain scan keeps a bug here from becoming a wrong mesh.
    for (int u = 0; u < triangleCount(); ++u) {
        if (!alive(u)) continue;
        bool inside = true;
        for (int i = 0; i < 3 && inside; ++i) {
            const Site a = site_[size_t(origin(3 * u + i))], b = site_[size_t(origin(next(3 * u + i)))];
            inside = orient(a.x, a.y, b.x, b.y, p.x, p.y) >= 0;
        }
        if (inside) return u;
    }
    throw Error("delaunay: no triangle holds the point (the mesh is broken)");
}

DelaunayMesh::Insertion DelaunayMesh::insert(glm::vec2 p) {
    const std::optional<Site> site = siteOf(p);
    if (!site)
        throw Error("delaunay: point (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ") lies outside the frame");
    const Site s = *site;
    const int t = locate(s, last_);
    last_ = t;
    const int corners[3] = {origin(3 * t), origin(3 * t + 1), origin(3 * t + 2)};
    const Site sites[3] = {site_[size_t(corners[0])], site_[size_t(corners[1])], site_[size_t(corners[2])]};
    int onEdge = -1;
    for (int i = 0; i < 3; ++i) {
        const Site a = sites[i], b = sites[i == 2 ? 0 : i + 1];
        if (a.x == s.x && a.y == s.y) return {corners[i], true};
        if (orient(a.x, a.y, b.x, b.y, s.x, s.y) == 0) onEdge = 3 * t + i;
    }
    int v = vertexCount();
    if (freeVertices_.empty()) {
        position_.push_back(p);
        site_.push_back(s);
    } else {
        v = freeVertices_.back();
        freeVertices_.pop_back();
        position_[size_t(v)] = p;
        site_[size_t(v)] = s;
    }

    if (onEdge < 0) {
        // Inside t = (a, b, c): three triangles around p.
        const int a = corners[0], b = corners[1], c = corners[2];
        const int oab = twin(3 * t), obc = twin(3 * t + 1), oca = twin(3 * t + 2);
        setTriangle(t, a, b, v);
        const int t1 = addTriangle(b, c, v), t2 = addTriangle(c, a, v);
        link(3 * t, oab);
        link(3 * t1, obc);
        link(3 * t2, oca);
        link(3 * t + 1, 3 * t1 + 2);
        link(3 * t + 2, 3 * t2 + 1);
        link(3 * t1 + 1, 3 * t2 + 2);
        for (const int h : {3 * t2, 3 * t1, 3 * t}) flips_.push_back(h);  // checked from the back
        legalize(v);
        return {v, false};
    }

    // On the edge a -> b of t = (a, b, c), and of u = (b, a, d) across it unless it is the boundary:
    // each split in two at p.
    const int h = onEdge, o = twin(h);
    const int a = origin(h), b = origin(next(h)), c = origin(prev(h));
    const int obc = twin(next(h)), oca = twin(prev(h));
    setTriangle(t, a, v, c);
    const int t2 = addTriangle(v, b, c);
    link(3 * t + 2, oca);
    link(3 * t2 + 1, obc);
    link(3 * t2 + 2, 3 * t + 1);
    // Checked from the back: u's and u2's edges first.
    for (const int h : {3 * t2 + 1, 3 * t + 2}) flips_.push_back(h);
    if (o >= 0) {
        const int u = triangleOf(o), d = origin(prev(o));
        const int oad = twin(next(o)), odb = twin(prev(o));
        setTriangle(u, b, v, d);
        const int u2 = addTriangle(v, a, d);
        link(3 * u, 3 * t2);
        link(3 * u + 2, odb);
        link(3 * u2, 3 * t);
        link(3 * u2 + 1, oad);
        link(3 * u2 + 2, 3 * u + 1);
        for (const int h : {3 * u2 + 1, 3 * u + 2}) flips_.push_back(h);
    }
    legalize(v);
    return {v, false};
}

[[gnu::always_inline]] inline void DelaunayMesh::flip(int h) {
    HalfEdge* const e = half_.data();
    const int g = e[h].twin, hp = prev(h), gp = prev(g);
    const int c = e[hp].origin, d = e[gp].origin, tgp = e[gp].twin, thp = e[hp].twin;
    e[h] = {d, tgp};
    e[g] = {c, thp};
    if (tgp >= 0) e[tgp].twin = h;
    if (thp >= 0) e[thp].twin = g;
    e[hp].twin = gp;
    e[gp].twin = hp;
    touch(triangleOf(h));
    touch(triangleOf(g));
}

void DelaunayMesh::legalize(int vertex) {
    // Lawson's flips around the new vertex p0, from the edges facing it in flips_, last first: an edge
    // is flipped when the vertex across it falls inside its triangle's circumcircle, and then the two
    // edges that newly face p0 are checked in turn, (pr, p1) and then (p1, pl). Only flips_ and changed_
    // grow here, so the other arrays are held as pointers, which no store makes the compiler reload.
    HalfEdge* const e = half_.data();
    const Site* const site = site_.data();
    const Site s0 = site[vertex];
    while (!flips_.empty()) {
        int a = flips_.back();
        flips_.pop_back();
        for (;;) {
            // a runs pr -> pl in (pr, pl, p0), b pl -> pr in (pl, pr, p1).
            const int b = e[a].twin;
            if (b < 0) break;
            const int bl = prev(b), p1 = e[bl].origin;
            const Site sr = site[e[a].origin], sl = site[e[b].origin], s1 = site[p1];
            if (!inCircle(s0.x, s0.y, sr.x, sr.y, sl.x, sl.y, s1.x, s1.y)) break;
            flip(a);  // they become (p1, pl, p0) and (p0, pr, p1)
            flips_.push_back(a);
            a = next(b);
        }
    }
}

void DelaunayMesh::restoreDelaunay() {
    // Lawson's flip algorithm: in any triangulation an edge that fails the in-circle test has a convex
    // quadrilateral, so it can be flipped, and flipping such edges until none is left ends in the
    // Delaunay triangulation. Each flip puts the quadrilateral's four sides on the list.
    HalfEdge* const e = half_.data();
    const Site* const site = site_.data();
    while (!flips_.empty()) {
        const int h = flips_.back();
        flips_.pop_back();
        const int g = e[h].twin;
        if (g < 0) continue;
        // h runs a -> b in (a, b, c), g b -> a in (b, a, d); they become (d, b, c) and (c, a, d).
        const int hn = next(h), hp = prev(h), gn = next(g), gp = prev(g);
        const Site sa = site[e[h].origin], sb = site[e[hn].origin], sc = site[e[hp].origin], sd = site[e[gp].origin];
        if (!inCircleFiltered(sa.x, sa.y, sb.x, sb.y, sc.x, sc.y, sd.x, sd.y)) continue;
        flip(h);
        flips_.insert(flips_.end(), {h, hn, g, gn});
    }
}

int DelaunayMesh::leavingEdge(int vertex) const {
    // The walk to a vertex's own site ends in a triangle that has it as a corner: no triangle holds
    // another vertex, inside or on an edge.
    const int t = locate(site_[size_t(vertex)], last_);
    for (int i = 0; i < 3; ++i)
        if (origin(3 * t + i) == vertex) return 3 * t + i;
    throw Error("delaunay: a vertex is not where its site is (the mesh is broken)");
}

void DelaunayMesh::remove(int vertex, int leaving) {
    if (vertex < kCorners || vertex >= vertexCount() || !hasVertex(vertex))
        throw Error("delaunay: vertex " + std::to_string(vertex) + " cannot be removed");
    const int h0 = leaving >= 0 && leaving < 3 * triangles_ && origin(leaving) == vertex ? leaving : leavingEdge(vertex);
    // Its star, counter-clockwise, from the side when it lies on one (the star is then open).
    int first = h0;
    for (int e = h0;;) {
        const int o = twin(e);
        if (o < 0) {
            first = e;
            break;
        }
        e = next(o);
        if (e == h0) break;
    }
    // The hole's boundary: ring[i] -> ring[i + 1] with outer[i] the half-edge across it (-1 on a side);
    // an open star closes with the side's straight edge from its last neighbour to its first.
    std::vector<int> star, ring, outer;
    for (int e = first;;) {
        star.push_back(triangleOf(e));
        ring.push_back(origin(next(e)));
        outer.push_back(twin(next(e)));
        const int o = twin(prev(e));
        if (o < 0) {
            ring.push_back(origin(prev(e)));
            outer.push_back(-1);
            break;
        }
        e = o;
        if (e == first) break;
    }
    // Ear clipping: a simple polygon always has an ear, a strictly convex corner whose triangle holds no
    // other corner of the polygon, on its edges either; its new side goes on the flip list.
    const auto at = [&](size_t i) { return site_[size_t(ring[i])]; };
    size_t used = 0;
    const auto make = [&](size_t ia, size_t ib, size_t ic, int ea, int eb, int ec) {
        const int t = star[used++];
        setTriangle(t, ring[ia], ring[ib], ring[ic]);
        link(3 * t, ea);
        link(3 * t + 1, eb);
        link(3 * t + 2, ec);
        return t;
    };
    std::vector<size_t> poly(ring.size());
    for (size_t i = 0; i < poly.size(); ++i) poly[i] = i;
    while (poly.size() > 3) {
        const size_t k = poly.size();
        size_t ear = k;
        for (size_t j = 0; j < k && ear == k; ++j) {
            const size_t ia = poly[(j + k - 1) % k], ib = poly[j], ic = poly[(j + 1) % k];
            const Site a = at(ia), b = at(ib), c = at(ic);
            if (orient(a.x, a.y, b.x, b.y, c.x, c.y) <= 0) continue;
            bool empty = true;
            for (size_t r = 0; r < k && empty; ++r) {
                const size_t ir = poly[r];
                if (ir == ia || ir == ib || ir == ic) continue;
                const Site p = at(ir);
                empty = !(orient(a.x, a.y, b.x, b.y, p.x, p.y) >= 0 && orient(b.x, b.y, c.x, c.y, p.x, p.y) >= 0 &&
                          orient(c.x, c.y, a.x, a.y, p.x, p.y) >= 0);
            }
            if (empty) ear = j;
        }
        if (ear == k) throw Error("delaunay: the hole of a removed vertex has no ear (the mesh is broken)");
        const size_t jp = (ear + k - 1) % k;
        const int t = make(poly[jp], poly[ear], poly[(ear + 1) % k], outer[poly[jp]], outer[poly[ear]], -1);
        outer[poly[jp]] = 3 * t + 2;  // the polygon's new side, poly[jp] -> poly[ear + 1], is across it
        flips_.push_back(3 * t + 2);
        poly.erase(poly.begin() + std::ptrdiff_t(ear));
    }
    const int t = make(poly[0], poly[1], poly[2], outer[poly[0]], outer[poly[1]], outer[poly[2]]);
    last_ = t;
    for (size_t i = used; i < star.size(); ++i) freeTriangle(star[i]);
    site_[size_t(vertex)] = {-1, -1};
    freeVertices_.push_back(vertex);
    restoreDelaunay();
}

std::optional<std::vector<int>> DelaunayMesh::move(const std::vector<std::pair<int, glm::vec2>>& moves, size_t mostHeld) {
    std::vector<int> kept;
    std::vector<int> sameSite;  // entries of moves that keep their vertex's site
    std::vector<int> slot(size_t(vertexCount()), -1);  // per vertex: its entry in moves while it moves
    std::vector<Site> to(moves.size());
    const auto onSide = [&](Site s) { return s.x == 0 || s.y == 0 || s.x == width_ || s.y == height_; };
    for (size_t i = 0; i < moves.size(); ++i) {
        const auto [v, p] = moves[i];
        if (v < kCorners || v >= vertexCount() || !hasVertex(v))
            throw Error("delaunay: vertex " + std::to_string(v) + " cannot be moved");
        const std::optional<Site> s = siteOf(p);
        if (!s)
            throw Error("delaunay: point (" + std::to_string(p.x) + ", " + std::to_string(p.y) + ") lies outside the frame");
        const Site now = site_[size_t(v)];
        if (s->x == now.x && s->y == now.y) {
            sameSite.push_back(int(i));
            continue;
        }
        // A vertex on a side holds the mesh's boundary straight.
        if (onSide(now)) {
            kept.push_back(v);
            continue;
        }
        slot[size_t(v)] = int(i);
        to[i] = *s;
    }
    const auto at = [&](int v) { return slot[size_t(v)] >= 0 ? to[size_t(slot[size_t(v)])] : site_[size_t(v)]; };
    std::vector<int> affected;
    for (int t = 0; t < triangles_; ++t) {
        if (!alive(t)) continue;
        if (slot[size_t(origin(3 * t))] >= 0 || slot[size_t(origin(3 * t + 1))] >= 0 || slot[size_t(origin(3 * t + 2))] >= 0)
            affected.push_back(t);
    }
    // With the sides fixed, a mesh whose triangles all keep a positive orientation is still a
    // triangulation of the rectangle. Where one folds or flattens, its moving corners stay; that can
    // fold a neighbour in turn, so their triangles are looked at again (each moving vertex's
    // triangles are listed, by vertex, in around). It ends at the latest when none moves (the mesh as
    // it was).
    std::vector<int> start(size_t(vertexCount()) + 1, 0), around;
    for (const int t : affected)
        for (int k = 0; k < 3; ++k)
            if (const int v = origin(3 * t + k); slot[size_t(v)] >= 0) ++start[size_t(v) + 1];
    for (size_t v = 1; v < start.size(); ++v) start[v] += start[v - 1];
    around.resize(size_t(start.back()));
    {
        std::vector<int> fill(start.begin(), start.end() - 1);
        for (const int t : affected)
            for (int k = 0; k < 3; ++k)
                if (const int v = origin(3 * t + k); slot[size_t(v)] >= 0) around[size_t(fill[size_t(v)]++)] = t;
    }
    std::vector<int> work(affected.rbegin(), affected.rend());
    while (!work.empty()) {
        const int t = work.back();
        work.pop_back();
        const int a = origin(3 * t), b = origin(3 * t + 1), c = origin(3 * t + 2);
        if (slot[size_t(a)] < 0 && slot[size_t(b)] < 0 && slot[size_t(c)] < 0) continue;
        const Site sa = at(a), sb = at(b), sc = at(c);
        if (orient(sa.x, sa.y, sb.x, sb.y, sc.x, sc.y) > 0) continue;
        for (const int v : {a, b, c}) {
            if (slot[size_t(v)] < 0) continue;
            slot[size_t(v)] = -1;
            kept.push_back(v);
            work.insert(work.end(), around.begin() + start[size_t(v)], around.begin() + start[size_t(v) + 1]);
        }
    }
    if (kept.size() > mostHeld) return std::nullopt;
    for (const int i : sameSite) position_[size_t(moves[size_t(i)].first)] = moves[size_t(i)].second;
    for (size_t i = 0; i < moves.size(); ++i) {
        const int v = moves[i].first;
        if (slot[size_t(v)] != int(i)) continue;
        site_[size_t(v)] = to[i];
        position_[size_t(v)] = moves[i].second;
    }
    // The edges of the triangles that changed shape, each once: an edge between two of them from the
    // side of its lower half-edge.
    std::vector<char> reshaped(size_t(triangles_), 0);
    for (const int t : affected)
        reshaped[size_t(t)] = slot[size_t(origin(3 * t))] >= 0 || slot[size_t(origin(3 * t + 1))] >= 0 ||
                              slot[size_t(origin(3 * t + 2))] >= 0;
    for (const int t : affected) {
        if (!reshaped[size_t(t)]) continue;
        touch(t);
        for (int h = 3 * t; h < 3 * t + 3; ++h) {
            const int o = twin(h);
            if (o >= 0 && (h < o || !reshaped[size_t(triangleOf(o))])) flips_.push_back(h);
        }
    }
    restoreDelaunay();
    return kept;
}

}  // namespace impasto
