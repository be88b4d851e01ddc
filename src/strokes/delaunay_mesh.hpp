// An incremental Delaunay triangulation of a rectangle, for the stroke bookkeeping of Litwinowicz 1997
// §3.C (impressionist_delaunay.hpp) and the curly style's anchor warp (anchor_warp.hpp): points go in
// one at a time (Lawson's flips), each found by a walk from the triangle of the point before, so
// spatially sorted input costs O(1) per point.
//
// Why our own and not cv::Subdiv2D: Subdiv2D's insertions (its quad-edge records and float predicates)
// were most of the impressionist frame's bookkeeping (bench/README.md has the figures); and it
// triangulates inside three far "outer" vertices instead of the frame. This mesh starts from the
// frame's two triangles, so every triangle is a real one and the frame's sides are its boundary.
//
// Robust by construction: positions are snapped to a lattice (by default 1/65536 px, finer than a float's
// step beyond 128 px, so most positions are taken exactly) and the orientation and in-circle tests are
// exact integer arithmetic (64 and 128 bits), so near-collinear or cocircular points (the initial
// 2-px grid is all cocircular quads) can never make the walk or the flips disagree with themselves.
// Cocircular points are decided by a symbolic perturbation, so a set of points has one triangulation,
// whatever order its points came in and however they moved there. Two points on one lattice site are
// one vertex.
//
// Kept from frame to frame (the impressionist strokes ride the flow): vertices move all at once, with
// Lawson's flips restoring the Delaunay property around the moves, and are taken out again, the hole
// triangulated anew; a move that would fold the mesh over is refused, and the caller takes that vertex
// out and inserts it where it went. A slot freed by a removal is taken by the next triangle or vertex.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <optional>
#include <utility>
#include <vector>

#include <glm/vec2.hpp>

namespace impasto {

class DelaunayMesh {
public:
    static constexpr int kCorners = 4;
    static constexpr float kLatticePerPx = 65536.f;  // the finest lattice (a power of two, as any must be)
    static constexpr float kMaxSidePx = 16384.f;     // sites below 2^30: the in-circle test fits 128 bits

    // The rectangle [0, width] x [0, height], as two triangles over its corners, which are vertices
    // 0 (0, 0), 1 (width, 0), 2 (width, height) and 3 (0, height), on a lattice of latticePerPx sites a
    // pixel. Room is reserved for `vertices`.
    DelaunayMesh(float width, float height, size_t vertices = 0, float latticePerPx = kLatticePerPx);

    struct Insertion {
        int vertex;    // the new vertex, or the one already on p's lattice site
        bool existed;  // p fell on an existing vertex: nothing changed
    };
    // p must lie in the rectangle (throws otherwise).
    Insertion insert(glm::vec2 p);

    // Takes out a vertex that is not a corner: its triangles give way to a triangulation of the hole,
    // made Delaunay by flips. `leaving`, if it is a half-edge from the vertex, spares finding one.
    void remove(int vertex, int leaving = -1);
    // Moves moves[i].first to moves[i].second (inside the rectangle; throws otherwise), all at once,
    // and flips edges until the mesh is Delaunay again. A vertex on the rectangle's sides does not
    // move, nor does one whose triangles would fold over or flatten with the others' moves: those are
    // returned, where they were. More of them than mostHeld, and nothing moves: none is returned.
    // Every triangle with a moved corner is listed by takeChanged.
    std::optional<std::vector<int>> move(const std::vector<std::pair<int, glm::vec2>>& moves,
                                         size_t mostHeld = SIZE_MAX);

    // Vertex and triangle numbers are below these; a removal leaves free slots among them.
    int vertexCount() const { return int(position_.size()); }
    int triangleCount() const { return triangles_; }
    bool hasVertex(int vertex) const { return site_[size_t(vertex)].x >= 0; }
    bool alive(int triangle) const { return half_[3 * size_t(triangle)].origin >= 0; }
    // The position a vertex was inserted with, or moved to; and its lattice site, in pixels, where the
    // mesh has it.
    glm::vec2 position(int vertex) const { return position_[size_t(vertex)]; }
    glm::vec2 site(int vertex) const {
        const Site s = site_[size_t(vertex)];
        return {float(double(s.x) * pxPerSite_), float(double(s.y) * pxPerSite_)};
    }

    // Half-edges: triangle t has 3t, 3t+1, 3t+2, positively oriented ((b - a) x (c - a) > 0: counter-
    // clockwise with y up, clockwise on screen); half-edge h runs from origin(h) to origin(next(h)).
    int origin(int halfEdge) const { return half_[size_t(halfEdge)].origin; }
    // The same edge seen from the neighbouring triangle, or -1 on the rectangle's boundary.
    int twin(int halfEdge) const { return half_[size_t(halfEdge)].twin; }
    static int next(int halfEdge) { return unsigned(halfEdge + 1) % 3u == 0 ? halfEdge - 2 : halfEdge + 1; }
    static int prev(int halfEdge) { return unsigned(halfEdge) % 3u == 0 ? halfEdge + 2 : halfEdge - 1; }

    // The triangle holding p, found by a walk from triangle `start` (the answer for a nearby point
    // makes it a step or two); -1 when p lies outside the rectangle. A point on an edge or a vertex
    // gets one of the triangles that share it.
    int triangleAt(glm::vec2 p, int start = 0) const;

    // The triangles written (made or changed) since the last call, each once; some may have been freed
    // since (alive() says). Every triangle an insertion makes has the new point as a corner, so after a
    // batch of insertions these are all the triangles that can be new.
    std::vector<int> takeChanged();

private:
    struct Site {
        int32_t x, y;  // at most 2^30; the predicates widen them to 64 bits
    };
    struct HalfEdge {
        int origin, twin;  // as origin() and twin() say
    };

    // p's lattice site, rounded to the nearest (halves away from zero); none when that site lies
    // outside the rectangle or p is not a number.
    std::optional<Site> siteOf(glm::vec2 p) const;
    static int triangleOf(int halfEdge) { return int(unsigned(halfEdge) / 3u); }
    int locate(Site p, int start) const;
    void setTriangle(int t, int a, int b, int c);  // its twins become -1 until linked
    int addTriangle(int a, int b, int c);          // setTriangle on a new triangle
    [[gnu::noinline]] void grow();                 // room for twice the triangles (rare: kept off the fast path)
    void touch(int t);                             // lists t in changed_ once per epoch
    void link(int a, int b);
    // h runs a -> b in (a, b, c), its twin b -> a in (b, a, d): they become (d, b, c) and (c, a, d),
    // h running d -> b and its twin c -> a.
    inline void flip(int h);
    void legalize(int vertex);                     // the edges in flips_, around the new vertex
    void restoreDelaunay();                        // any edges in flips_, in any triangulation
    int leavingEdge(int vertex) const;             // a half-edge from the vertex, by a walk
    void freeTriangle(int t);

    double lattice_, pxPerSite_;             // sites a pixel, and its inverse (exact: a power of two)
    int64_t width_, height_;                 // in lattice units
    std::vector<glm::vec2> position_;        // per vertex
    std::vector<Site> site_;                 // per vertex
    // Storage that resize() leaves unwritten: the room for triangles to come is not zeroed first (a
    // triangle's entries are written whole when it is made).
    template <class T>
    struct Unset : std::allocator<T> {
        template <class U>
        struct rebind {
            using other = Unset<U>;
        };
        template <class U>
        void construct(U* p) noexcept {
            ::new (static_cast<void*>(p)) U;
        }
    };
    int triangles_ = 0;
    std::vector<HalfEdge, Unset<HalfEdge>> half_;  // 3 per triangle, room for more beyond triangles_
    std::vector<uint32_t, Unset<uint32_t>> stamp_; // per triangle: the epoch it was last listed in changed_
    std::vector<int> changed_;
    uint32_t epoch_ = 1;
    int last_ = 0;                           // where the next walk starts
    std::vector<int> flips_;                 // legalize's work list, kept between insertions
    std::vector<int> freeTriangles_, freeVertices_;
};

}  // namespace impasto
