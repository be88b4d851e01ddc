// The incremental Delaunay mesh under Litwinowicz 1997 §3.C's bookkeeping: a valid triangulation of the
// whole frame, Delaunay at every edge, the same triangles as cv::Subdiv2D for points in general position,
// and unbroken by the degenerate input video gives it (grids, repeated points, points on the sides).
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include <glm/ext/vector_double2.hpp>
#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "strokes/delaunay_mesh.hpp"

using namespace impasto;

namespace {

double cross(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

// Asserts the structure (twins, orientation, area, Euler) and the empty-circle property of every edge
// (in doubles, with a tolerance for cocircular sites); returns the number of triangles checked.
int checkMesh(const DelaunayMesh& mesh, double width, double height) {
    const auto pos = [&](int v) { return glm::dvec2(mesh.position(v)); };
    double area = 0.0;
    int boundary = 0, notDelaunay = 0, triangles = 0, vertices = 0;
    for (int v = 0; v < mesh.vertexCount(); ++v) vertices += mesh.hasVertex(v);
    for (int t = 0; t < mesh.triangleCount(); ++t) {
        if (!mesh.alive(t)) continue;
        ++triangles;
        const glm::dvec2 a = pos(mesh.origin(3 * t)), b = pos(mesh.origin(3 * t + 1)), c = pos(mesh.origin(3 * t + 2));
        const double twice = cross(a, b, c);
        EXPECT_GT(twice, 0.0) << "triangle " << t << " is not positively oriented";
        area += 0.5 * twice;
        for (int i = 0; i < 3; ++i) {
            const int h = 3 * t + i, o = mesh.twin(h);
            if (o < 0) {
                ++boundary;
                continue;
            }
            EXPECT_EQ(mesh.twin(o), h);
            EXPECT_EQ(mesh.origin(o), mesh.origin(DelaunayMesh::next(h)));
            EXPECT_EQ(mesh.origin(DelaunayMesh::next(o)), mesh.origin(h));
            // The vertex across the edge lies outside the circle through a b c (or on it).
            const glm::dvec2 d = pos(mesh.origin(DelaunayMesh::prev(o)));
            const glm::dvec2 ad = a - d, bd = b - d, cd = c - d;
            const double det = glm::dot(ad, ad) * (bd.x * cd.y - cd.x * bd.y) + glm::dot(bd, bd) * (cd.x * ad.y - ad.x * cd.y) +
                               glm::dot(cd, cd) * (ad.x * bd.y - bd.x * ad.y);
            const double scale = glm::dot(ad, ad) * glm::dot(bd, bd) + glm::dot(cd, cd) * glm::dot(cd, cd) + 1.0;
            if (det > 1e-9 * scale) ++notDelaunay;
        }
    }
    EXPECT_EQ(notDelaunay, 0);
    EXPECT_NEAR(area, width * height, 1e-6 * width * height);
    // A triangulation of a convex polygon with V vertices, B of them on its boundary (as many as boundary
    // edges), has 2V - B - 2 triangles.
    EXPECT_EQ(triangles, 2 * vertices - boundary - 2);
    return triangles;
}

using Tri = std::array<std::pair<float, float>, 3>;

std::set<Tri> trianglesOf(const DelaunayMesh& mesh) {
    std::set<Tri> out;
    for (int t = 0; t < mesh.triangleCount(); ++t) {
        if (!mesh.alive(t)) continue;
        Tri k;
        for (int i = 0; i < 3; ++i) {
            const glm::vec2 p = mesh.position(mesh.origin(3 * t + i));
            k[size_t(i)] = {p.x, p.y};
        }
        std::sort(k.begin(), k.end());
        out.insert(k);
    }
    return out;
}

}  // namespace

TEST(DelaunayMesh, StartsAsTheFramesTwoTriangles) {
    DelaunayMesh mesh(64.f, 48.f);
    EXPECT_EQ(mesh.vertexCount(), 4);
    EXPECT_EQ(mesh.triangleCount(), 2);
    EXPECT_EQ(mesh.position(2), glm::vec2(64.f, 48.f));
    checkMesh(mesh, 64.0, 48.0);
    EXPECT_EQ(mesh.takeChanged().size(), 2u);
    EXPECT_TRUE(mesh.takeChanged().empty());
}

// For points in general position the Delaunay triangulation is unique: the same triangles as OpenCV's.
TEST(DelaunayMesh, RandomPointsGiveSubdiv2DsTriangles) {
    const int w = 120, h = 90;
    cv::RNG rng(3);
    std::vector<cv::Point2f> pts;
    // On a 1/1024 px lattice, so that the mesh takes the positions exactly and the check in doubles
    // judges the same points.
    const auto coordinate = [&](int side) { return float(rng.uniform(512, side * 1024 - 512)) / 1024.f; };
    for (int i = 0; i < 2000; ++i) pts.emplace_back(coordinate(w), coordinate(h));
    DelaunayMesh mesh{float(w), float(h)};
    cv::Subdiv2D subdiv(cv::Rect(-1, -1, w + 3, h + 3));
    for (cv::Point2f c : {cv::Point2f(0, 0), cv::Point2f(float(w), 0), cv::Point2f(float(w), float(h)), cv::Point2f(0, float(h))})
        subdiv.insert(c);
    for (const cv::Point2f& p : pts) {
        EXPECT_FALSE(mesh.insert({p.x, p.y}).existed);
        subdiv.insert(p);
    }
    EXPECT_EQ(checkMesh(mesh, w, h), 2 * 2004 - 4 - 2);
    std::vector<cv::Vec6f> list;
    subdiv.getTriangleList(list);
    std::set<Tri> theirs;
    for (const cv::Vec6f& t : list) {
        Tri k{{{t[0], t[1]}, {t[2], t[3]}, {t[4], t[5]}}};
        bool inside = true;
        for (const auto& [x, y] : k) inside &= x >= 0.f && y >= 0.f && x <= float(w) && y <= float(h);
        if (!inside) continue;  // Subdiv2D's triangles with its far outer vertices
        std::sort(k.begin(), k.end());
        theirs.insert(k);
    }
    // Subdiv2D lacks the hull's triangles along the sides (its outer vertices swallow them); away from
    // the sides the two agree triangle for triangle.
    const std::set<Tri> ours = trianglesOf(mesh);
    int compared = 0;
    for (const Tri& t : ours) {
        bool nearSide = false;
        for (const auto& [x, y] : t) nearSide |= x < 8.f || y < 8.f || x > float(w) - 8.f || y > float(h) - 8.f;
        if (nearSide) continue;
        ++compared;
        EXPECT_TRUE(theirs.count(t)) << "(" << t[0].first << ", " << t[0].second << ") (" << t[1].first << ", "
                                     << t[1].second << ") (" << t[2].first << ", " << t[2].second << ")";
    }
    EXPECT_GT(compared, 2500);
}

// The initial stroke grid is cocircular everywhere, and video repeats points and puts them on the
// frame's sides; the exact tests keep the mesh whole.
TEST(DelaunayMesh, GridsRepeatsAndSidesKeepItValid) {
    const float w = 40.f, h = 30.f;
    DelaunayMesh mesh(w, h);
    int added = 0;
    for (float y = 0.f; y <= h; y += 2.f)
        for (float x = 0.f; x <= w; x += 2.f) added += !mesh.insert({x, y}).existed;
    EXPECT_EQ(added, 21 * 16 - 4);  // every lattice point but the four corners
    checkMesh(mesh, w, h);
    // The same points again, and points a hair apart (one lattice site), are the existing vertices.
    for (float y = 0.f; y <= h; y += 2.f)
        for (float x = 0.f; x <= w; x += 2.f) {
            const DelaunayMesh::Insertion again = mesh.insert({x, y});
            EXPECT_TRUE(again.existed);
            EXPECT_EQ(mesh.position(again.vertex), glm::vec2(x, y));
            EXPECT_EQ(mesh.insert({x + 2e-6f, y}).vertex, again.vertex);
        }
    // Points on the grid lines between vertices: edge splits, inside and on the sides.
    mesh.takeChanged();
    for (float x = 1.f; x < w; x += 2.f) {
        EXPECT_FALSE(mesh.insert({x, 0.f}).existed);
        EXPECT_FALSE(mesh.insert({x, 10.f}).existed);
    }
    EXPECT_FALSE(mesh.takeChanged().empty());
    checkMesh(mesh, w, h);
}

// Every triangle an insertion makes is listed by takeChanged, and has the new point as a corner.
TEST(DelaunayMesh, ChangedTrianglesAreTheNewOnes) {
    DelaunayMesh mesh(50.f, 50.f);
    cv::RNG rng(11);
    for (int i = 0; i < 300; ++i) mesh.insert({float(rng.uniform(0, 50 * 1024)) / 1024.f, float(rng.uniform(0, 50 * 1024)) / 1024.f});
    const std::set<Tri> before = trianglesOf(mesh);
    mesh.takeChanged();
    const glm::vec2 p(25.3f, 24.7f);
    const int v = mesh.insert(p).vertex;
    const std::vector<int> changed = mesh.takeChanged();
    std::set<int> listed(changed.begin(), changed.end());
    EXPECT_EQ(listed.size(), changed.size());
    int fresh = 0;
    for (int t = 0; t < mesh.triangleCount(); ++t) {
        Tri k;
        bool hasP = false;
        for (int i = 0; i < 3; ++i) {
            const int c = mesh.origin(3 * t + i);
            hasP |= c == v;
            k[size_t(i)] = {mesh.position(c).x, mesh.position(c).y};
        }
        std::sort(k.begin(), k.end());
        if (before.count(k)) continue;
        ++fresh;
        EXPECT_TRUE(hasP);
        EXPECT_TRUE(listed.count(t)) << "triangle " << t << " is new but not listed";
    }
    EXPECT_GE(fresh, 3);
    checkMesh(mesh, 50.0, 50.0);
}

TEST(DelaunayMesh, PointsOutsideTheFrameAreRefused) {
    DelaunayMesh mesh(10.f, 10.f);
    EXPECT_THROW(mesh.insert({-0.01f, 5.f}), Error);
    EXPECT_THROW(mesh.insert({5.f, 10.01f}), Error);
    EXPECT_THROW(mesh.insert({std::nanf(""), 5.f}), Error);
    EXPECT_THROW(DelaunayMesh(0.f, 10.f), Error);
    EXPECT_THROW(DelaunayMesh(10.f, 20000.f), Error);
    EXPECT_EQ(mesh.vertexCount(), 4);
}

// triangleAt: the triangle that holds a point (a plain scan of every triangle agrees), from any
// start; none outside the rectangle.
TEST(DelaunayMesh, TriangleAtFindsTheHoldingTriangleFromAnyStart) {
    std::mt19937 rng(1997);
    std::uniform_real_distribution<float> x(0.f, 640.f), y(0.f, 480.f);
    DelaunayMesh mesh(640.f, 480.f);
    for (int i = 0; i < 300; ++i) mesh.insert({x(rng), y(rng)});
    const auto holds = [&](int t, glm::dvec2 p) {
        for (int i = 0; i < 3; ++i) {
            const glm::dvec2 a(mesh.position(mesh.origin(3 * t + i)));
            const glm::dvec2 b(mesh.position(mesh.origin(DelaunayMesh::next(3 * t + i))));
            if (cross(a, b, p) < -1e-3) return false;
        }
        return true;
    };
    int start = 0;
    for (int i = 0; i < 2000; ++i) {
        const glm::vec2 p = i % 2 ? glm::vec2(x(rng), y(rng)) : glm::vec2(float(rng() % 641), float(rng() % 481));
        const int t = mesh.triangleAt(p, start);
        ASSERT_GE(t, 0) << p.x << "," << p.y;
        EXPECT_TRUE(holds(t, glm::dvec2(p))) << p.x << "," << p.y;
        int scanned = -1;
        for (int u = 0; u < mesh.triangleCount() && scanned < 0; ++u)
            if (holds(u, glm::dvec2(p))) scanned = u;
        EXPECT_GE(scanned, 0);
        start = i % 3 ? t : int(rng() % uint32_t(mesh.triangleCount()));
    }
    for (const glm::vec2 p : {glm::vec2(-0.5f, 10.f), glm::vec2(10.f, 480.5f), glm::vec2(641.f, 0.f),
                              glm::vec2(NAN, 5.f), glm::vec2(1e30f, 1e30f)})
        EXPECT_EQ(mesh.triangleAt(p), -1) << p.x << "," << p.y;
    EXPECT_GE(mesh.triangleAt({640.f, 480.f}, 12345), 0);  // a corner; a start out of range is ignored
}

namespace {

// A point on a 1/1024 px lattice inside w x h: the mesh takes it exactly, and points in general
// position have one Delaunay triangulation, so two meshes of them can be compared triangle for triangle.
glm::vec2 latticePoint(std::mt19937& rng, int w, int h) {
    return {float(rng() % uint32_t(w * 1024 - 1) + 1) / 1024.f, float(rng() % uint32_t(h * 1024 - 1) + 1) / 1024.f};
}

std::set<Tri> freshTriangles(const std::vector<glm::vec2>& points, float w, float h) {
    DelaunayMesh fresh(w, h);
    for (const glm::vec2 p : points) fresh.insert(p);
    return trianglesOf(fresh);
}

}  // namespace

// Removing vertices leaves the Delaunay triangulation of the rest, the one a fresh mesh of them has;
// their slots go to the next insertions.
TEST(DelaunayMesh, RemovalsLeaveTheTriangulationOfTheRest) {
    const int w = 64, h = 48;
    std::mt19937 rng(7);
    DelaunayMesh mesh{float(w), float(h)};
    std::vector<int> vertex;
    std::vector<glm::vec2> point;
    for (int i = 0; i < 1500; ++i) {
        // Some on the sides, where a vertex's star is open.
        glm::vec2 p = latticePoint(rng, w, h);
        if (i % 50 == 0) p.x = 0.f;
        if (i % 50 == 25) p.y = float(h);
        const DelaunayMesh::Insertion ins = mesh.insert(p);
        ASSERT_FALSE(ins.existed);
        vertex.push_back(ins.vertex);
        point.push_back(p);
    }
    std::vector<size_t> order(vertex.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<char> gone(vertex.size(), 0);
    for (size_t k = 0; k < order.size() * 2 / 3; ++k) {
        mesh.remove(vertex[order[k]], k % 2 ? -1 : 3 * mesh.triangleAt(point[order[k]]));
        gone[order[k]] = 1;
    }
    checkMesh(mesh, w, h);
    std::vector<glm::vec2> rest;
    for (size_t i = 0; i < point.size(); ++i)
        if (!gone[i]) rest.push_back(point[i]);
    EXPECT_EQ(trianglesOf(mesh), freshTriangles(rest, float(w), float(h)));
    // The freed slots are taken again; the numbers stay below the most there were.
    const int slots = mesh.vertexCount(), triangleSlots = mesh.triangleCount();
    for (int i = 0; i < 600; ++i) rest.push_back(latticePoint(rng, w, h)), mesh.insert(rest.back());
    EXPECT_EQ(mesh.vertexCount(), slots);
    EXPECT_LE(mesh.triangleCount(), triangleSlots);
    checkMesh(mesh, w, h);
    EXPECT_EQ(trianglesOf(mesh), freshTriangles(rest, float(w), float(h)));
    EXPECT_THROW(mesh.remove(2), Error);  // a corner
}

// The stroke grid is cocircular everywhere; its vertices, and those on the sides, come out whole.
TEST(DelaunayMesh, RemovalsFromAGridKeepItValid) {
    const float w = 40.f, h = 30.f;
    DelaunayMesh mesh(w, h);
    std::vector<int> vertex;
    for (float y = 0.f; y <= h; y += 2.f)
        for (float x = 0.f; x <= w; x += 2.f)
            if (const DelaunayMesh::Insertion ins = mesh.insert({x, y}); !ins.existed) vertex.push_back(ins.vertex);
    std::mt19937 rng(3);
    std::shuffle(vertex.begin(), vertex.end(), rng);
    for (size_t k = 0; k < vertex.size(); ++k) {
        mesh.remove(vertex[k]);
        if (k % 40 == 0) checkMesh(mesh, w, h);
    }
    EXPECT_EQ(checkMesh(mesh, w, h), 2);  // the frame's two triangles again
}

// Moves, with the vertices the mesh would not move taken out and put in again where they went, end in
// the triangulation a fresh mesh of the new places has: small steps (flips), large ones (folds), a
// shared pan, and steps onto and off the sides.
TEST(DelaunayMesh, MovesEndInTheTriangulationOfTheNewPlaces) {
    const int w = 80, h = 60;
    std::mt19937 rng(1997);
    DelaunayMesh mesh{float(w), float(h)};
    std::vector<int> vertex;
    std::vector<glm::vec2> point;
    for (int i = 0; i < 2000; ++i) {
        point.push_back(latticePoint(rng, w, h));
        vertex.push_back(mesh.insert(point.back()).vertex);
    }
    std::normal_distribution<float> small(0.f, 0.3f), large(0.f, 6.f);
    size_t refused = 0;
    for (int round = 0; round < 6; ++round) {
        std::vector<std::pair<int, glm::vec2>> moves;
        std::vector<int> of(size_t(mesh.vertexCount()), -1);  // per vertex, its point
        for (size_t i = 0; i < point.size(); ++i) {
            if (round == 2 && i % 3) continue;  // some stay
            glm::vec2 d = round == 3 ? glm::vec2(1.5f, -0.75f) : glm::vec2(small(rng), small(rng));
            if (round >= 4 && i % 10 == 0) d = {large(rng), large(rng)};
            glm::vec2 p = glm::clamp(point[i] + d, glm::vec2(1.f / 1024.f), glm::vec2(float(w), float(h)) - 1.f / 1024.f);
            p = glm::round(p * 1024.f) / 1024.f;
            if (round == 5 && i % 97 == 0) p.y = 0.f;  // onto a side
            point[i] = p;
            of[size_t(vertex[i])] = int(i);
            moves.emplace_back(vertex[i], p);
        }
        mesh.takeChanged();
        if (round == 4) {
            // More held back than allowed: nothing moves.
            const std::set<Tri> before = trianglesOf(mesh);
            EXPECT_FALSE(mesh.move(moves, 10).has_value());
            EXPECT_EQ(trianglesOf(mesh), before);
        }
        const std::vector<int> kept = mesh.move(moves).value();
        const std::vector<int> changed = mesh.takeChanged();
        EXPECT_FALSE(changed.empty());
        refused += kept.size();
        for (const int v : kept) mesh.remove(v);
        for (const int v : kept) {
            const size_t i = size_t(of[size_t(v)]);
            const DelaunayMesh::Insertion ins = mesh.insert(point[i]);
            ASSERT_FALSE(ins.existed);
            vertex[i] = ins.vertex;
        }
        checkMesh(mesh, w, h);
        EXPECT_EQ(trianglesOf(mesh), freshTriangles(point, float(w), float(h))) << "round " << round;
    }
    EXPECT_GT(refused, 100u);  // the large steps fold the mesh, and the side vertices do not move
    EXPECT_THROW(mesh.move({{vertex[0], glm::vec2(-1.f, 5.f)}}), Error);
    EXPECT_THROW(mesh.move({{1, glm::vec2(5.f, 5.f)}}), Error);  // a corner
}
