#include "strokes/impressionist_coherence.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <latch>
#include <numeric>
#include <utility>

#include <glm/geometric.hpp>

#include "base/error.hpp"
#include "strokes/impressionist_clipping.hpp"
#include "strokes/impressionist_colour.hpp"
#include "strokes/impressionist_delaunay.hpp"
#include "strokes/impressionist_sampling.hpp"
#include "strokes/parallel_tasks.hpp"
#include "track/dominant_motion.hpp"

namespace impasto {

namespace {

constexpr uint64_t kPurposeNewOrder = 0x7E3D0ull;

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Union-find "who replaced whom" (§3.C: a discarded point is compared through its replacement).
int replacement(std::vector<int>& rep, int i) {
    while (rep[size_t(i)] != i) {
        rep[size_t(i)] = rep[size_t(rep[size_t(i)])];
        i = rep[size_t(i)];
    }
    return i;
}

}  // namespace

ImpressionistStrokeSet::ImpressionistStrokeSet(ImpressionistParams params, uint64_t seed, GradientFillHook pullPush)
    : params_(std::move(params)), seed_(seed), pullPush_(std::move(pullPush)) {}

void ImpressionistStrokeSet::place(int width, int height) {
    if (width <= 0 || height <= 0) throw Error("impressionist: empty frame");
    width_ = width;
    height_ = height;
    // A restart draws a new order per restart but keeps ids growing, so ids stay unique over a clip.
    strokes_ = initialStrokes(width_, height_, params_, seed_ ^ (frame_ * 0x9E3779B97F4A7C15ull));
    for (auto& s : strokes_) s.id += nextId_;
    nextId_ += uint32_t(strokes_.size());
    mesh_.emplace(width_, height_);
    vertex_.clear();
    ++frame_;
}

ImpressionistUpdateStats ImpressionistStrokeSet::restart(const cv::Mat& rgb8) {
    if (rgb8.empty()) throw Error("impressionist: empty frame");
    place(rgb8.cols, rgb8.rows);
    ImpressionistUpdateStats stats;
    shade(prepareShading(rgb8, &stats), &stats);
    return stats;
}

ImpressionistUpdateStats ImpressionistStrokeSet::advance(const cv::Mat& rgb8, const cv::Mat& flow,
                                                         const cv::Matx23f& shared) {
    if (strokes_.empty() && width_ == 0) return restart(rgb8);
    if (rgb8.cols != width_ || rgb8.rows != height_) throw Error("impressionist: the frame size changed");
    ImpressionistUpdateStats stats = moveAddDelete(flow, shared);
    shade(prepareShading(rgb8, &stats), &stats);
    return stats;
}

struct ImpressionistStrokeSet::Moved {
    std::vector<glm::vec2> centres;  // of the strokes still in the frame, in their order
    std::vector<int> vertices;       // per centre, its vertex in the kept mesh; empty: the mesh is made afresh
    std::vector<std::pair<size_t, ImpressionistStroke>> taken;  // with its place in the last order
};

struct ImpressionistStrokeSet::Plan {
    DelaunayRefinement mesh;
    std::vector<int> display;  // point index (as in mesh.edges) per drawing position
    std::vector<int> rep;      // per point, the point that replaced it (itself: none)
    std::vector<char> pruned;  // per point, 1: the mesh does not need it; empty: none was looked at
};

ImpressionistUpdateStats ImpressionistStrokeSet::moveAddDelete(const cv::Mat& flow, const cv::Matx23f& shared,
                                                               std::vector<RemovedStroke>* removed) {
    ImpressionistUpdateStats stats;
    Moved moved = moveCentres(flow, shared, removed, stats);
    Plan plan = planAddDelete(moved, stats);
    reorder(plan, moved, removed, nullptr, stats);
    return stats;
}

ImpressionistUpdateStats ImpressionistStrokeSet::advance(const cv::Mat& flow, const cv::Matx23f& shared,
                                                         const std::function<ImpressionistShading()>& makeShading,
                                                         std::vector<RemovedStroke>* removed) {
    ImpressionistUpdateStats stats;
    Moved moved = moveCentres(flow, shared, removed, stats);
    // Task 0 the mesh, task 1 makeShading, then the chunks of the strokes that stay, which wait for the
    // shading. The threads claim the tasks in order, so a chunk waits only while makeShading runs on
    // another thread, and one thread alone runs them one after the other.
    const std::span<ImpressionistStroke> kept(strokes_);
    // Small enough for the last chunks to spread over the threads; each is shaded on its own thread.
    constexpr size_t kChunk = 2048;
    static_assert(kChunk <= kStrokesPerTask);
    const size_t chunks = (kept.size() + kChunk - 1) / kChunk;
    if (removed) unshaded_.resize(kept.size());
    std::optional<ImpressionistShading> shading;
    std::latch ready(1);
    std::vector<ImpressionistUpdateStats> chunkStats(chunks);
    Plan plan;
    forEachTask(2 + chunks, 2 + chunks, [&](size_t task) {
        if (task == 0) {
            plan = planAddDelete(moved, stats);
        } else if (task == 1) {
            // Counted down however makeShading ends: when it throws, the chunks shade nothing and
            // forEachTask rethrows.
            const struct Ready {
                std::latch& latch;
                ~Ready() { latch.count_down(); }
            } done{ready};
            shading = makeShading();
        } else {
            ready.wait();
            if (!shading) return;
            const size_t from = (task - 2) * kChunk;
            const std::span<ImpressionistStroke> chunk = kept.subspan(from, std::min(kChunk, kept.size() - from));
            if (removed) std::copy(chunk.begin(), chunk.end(), unshaded_.begin() + std::ptrdiff_t(from));
            shadeStrokes(*shading, chunk, &chunkStats[task - 2]);
        }
    });
    for (const ImpressionistUpdateStats& c : chunkStats) {
        stats.colourMs += c.colourMs;
        stats.orientationMs += c.orientationMs;
        stats.clippingMs += c.clippingMs;
    }
    reorder(plan, moved, removed, &*shading, stats);
    return stats;
}

ImpressionistStrokeSet::Moved ImpressionistStrokeSet::moveCentres(const cv::Mat& flow, const cv::Matx23f& shared,
                                                                  std::vector<RemovedStroke>* removed,
                                                                  ImpressionistUpdateStats& stats) {
    if (flow.type() != CV_32FC2 || flow.cols != width_ || flow.rows != height_)
        throw Error("impressionist: the flow must be CV_32FC2 of the frame's size");
    const auto t0 = std::chrono::steady_clock::now();
    // §3.C: the flow is a displacement field for the centres, sampled bilinearly (subpixel). The motion
    // the frame shares is applied exactly; of the rest, steps shorter than flowNoisePx are the flow's
    // noise (params.hpp) and leave the centre where the shared motion put it.
    const float noise2 = params_.flowNoisePx * params_.flowNoisePx;
    // For the strokes taken out: the last order's places, each stroke's from before the move.
    if (removed) {
        removed->clear();
        last_.resize(strokes_.size());
        for (size_t i = 0; i < strokes_.size(); ++i) last_[i] = {strokes_[i].centre, strokes_[i].id, false};
        lastIndex_.clear();
    }
    Moved moved;
    // Each centre on its own, over the cores; then those still in the frame, in order, kept in place.
    const BilinearReader<cv::Vec2f> flowAt(flow);
    const auto ahead = [&](const ImpressionistStroke& s) { flowAt.prefetch(s.centre); };
    forEachItem(strokes_, kStrokesPerTask, ahead, [&](ImpressionistStroke& s) {
        const cv::Vec2f d = flowAt(s.centre);
        const glm::vec2 centre = mapPoint(shared, s.centre);
        const glm::vec2 local = s.centre + glm::vec2(d[0], d[1]) - centre;
        s.centre = glm::dot(local, local) >= noise2 ? centre + local : centre;
    });
    std::vector<ImpressionistStroke>& old = strokes_;
    moved.centres.reserve(old.size());
    const bool meshed = vertex_.size() == old.size();  // else the mesh is made afresh
    if (meshed) moved.vertices.reserve(old.size());
    size_t kept = 0;
    for (size_t i = 0; i < old.size(); ++i) {
        ImpressionistStroke& s = old[i];
        if (s.centre.x >= 0.f && s.centre.y >= 0.f && s.centre.x < float(width_) && s.centre.y < float(height_)) {
            moved.centres.push_back(s.centre);
            if (meshed) moved.vertices.push_back(vertex_[i]);
            if (removed) lastIndex_.push_back(i);
            if (kept != i) old[kept] = std::move(s);
            ++kept;
        } else {
            ++stats.movedOut;
            if (removed) {
                last_[i].gone = true;
                moved.taken.emplace_back(i, std::move(s));
            }
        }
    }
    old.resize(kept);
    stats.triangulateMs += msSince(t0);
    return moved;
}

ImpressionistStrokeSet::Plan ImpressionistStrokeSet::planAddDelete(const Moved& moved,
                                                                   ImpressionistUpdateStats& stats) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<glm::vec2>& centres = moved.centres;
    RefineRules rules;
    rules.maxArea = params_.maxTriangleAreaPx2;
    rules.maxRadius = params_.coverRadiusPx;
    rules.redundantFraction = params_.redundantFraction;
    const size_t n = centres.size();
    Plan plan;
    std::vector<int>& display = plan.display;
    // Once the mesh's added points and edges are final, beside the removable flags (refineMesh): the
    // drawing order and the closeness test, which need the edges but not the flags.
    const auto orderAndClose = [&](const DelaunayRefinement& mesh) {
        // §3.C: new strokes get fresh ids and perturbations, are shuffled among themselves and spread
        // uniformly through the old drawing order, which is kept.
        const size_t m = mesh.added.size();
        std::vector<int> newOrder(m);
        std::iota(newOrder.begin(), newOrder.end(), int(n));
        seededShuffle(newOrder, seed_ ^ frame_, kPurposeNewOrder);
        display.reserve(n + m);
        size_t nextOld = 0;
        for (size_t k = 0; k < m; ++k) {
            // New stroke k sits at position floor((k + 0.5) (n + m) / m): evenly spaced through the list.
            const size_t at = size_t((double(k) + 0.5) * double(n + m) / double(m));
            while (display.size() < at && nextOld < n) display.push_back(int(nextOld++));
            display.push_back(newOrder[k]);
        }
        while (nextOld < n) display.push_back(int(nextOld++));
        std::vector<int> rank(n + m);
        for (size_t pos = 0; pos < display.size(); ++pos) rank[size_t(display[pos])] = int(pos);

        // §3.C: along each triangulation edge, of two strokes closer than closenessPx the one drawn further
        // back goes; a point already discarded is compared through the stroke that replaced it.
        std::vector<glm::vec2> position(centres);  // per point index, as in mesh.edges
        position.insert(position.end(), mesh.added.begin(), mesh.added.end());
        std::vector<int> replaced(n + m);
        std::iota(replaced.begin(), replaced.end(), 0);
        const float close2 = params_.closenessPx * params_.closenessPx;
        for (auto [a, b] : mesh.edges) {
            a = replacement(replaced, a);
            b = replacement(replaced, b);
            if (a == b) continue;
            const glm::vec2 d = position[size_t(a)] - position[size_t(b)];
            if (glm::dot(d, d) >= close2) continue;
            if (rank[size_t(a)] < rank[size_t(b)]) std::swap(a, b);  // a: in front, b: behind
            replaced[size_t(b)] = a;
        }
        plan.rep = std::move(replaced);
    };
    plan.mesh = mesh_->refine(centres, moved.vertices, rules, orderAndClose);
    const DelaunayRefinement& mesh = plan.mesh;
    const std::vector<int>& rep = plan.rep;
    stats.refineRounds = mesh.rounds;
    const size_t m = mesh.added.size();

    // Beyond the paper (params.hpp, redundantFraction): the converse of the split rule. A stroke the mesh
    // does not need goes: one whose removal alone would leave every re-triangulated triangle in its place
    // within redundantFraction (< 1) of the bound that applies to it (refineMesh works that out). Without
    // it only the closeness test deletes, and centres that a passing object or the flow's noise spread
    // out and the split rule filled in stay that dense for good once the region is still again; their new
    // neighbours land >= 1.2 px away, far beyond 0.25 px. No triangle beyond the bound appears, so
    // coverage holds and the next frame does not split it again (no add/delete churn); the initial grid
    // is never thinned. From the back of the display order forward, as the closeness test prefers; a
    // stroke next to one deleted this frame (by either test) waits for the next frame, its star having
    // changed.
    if (!mesh.removable.empty()) {
        std::vector<char>& pruned = plan.pruned;
        pruned.assign(n + m, 0);
        // Blocked: deleted, or next to a deletion. Only removable strokes are ever looked at, so a prune
        // needs its removable neighbours alone: the arcs between removable strokes, sorted by the first.
        // Both from chunks of the edges over the cores, each chunk listing its own, then joined: marks
        // commute, and the arcs are sorted.
        std::vector<char> blocked(n + m);
        for (size_t i = 0; i < n + m; ++i) blocked[i] = rep[i] != int(i);
        constexpr size_t kEdgesPerTask = 65536;
        const size_t chunks = (mesh.edges.size() + kEdgesPerTask - 1) / kEdgesPerTask;
        std::vector<std::vector<int>> nextToDeleted(chunks);
        std::vector<std::vector<std::pair<int, int>>> chunkArcs(chunks);
        forEachTask(chunks, workerCount(mesh.edges.size(), kEdgesPerTask), [&](size_t c) {
            const int* const replaced = rep.data();
            const char* const removable = mesh.removable.data();
            // Filled apart and stored once (forEachTask).
            std::vector<int> block;
            std::vector<std::pair<int, int>> arc;
            const size_t end = std::min(mesh.edges.size(), (c + 1) * kEdgesPerTask);
            for (size_t k = c * kEdgesPerTask; k < end; ++k) {
                const auto [a, b] = mesh.edges[k];
                if (replaced[a] != a) block.push_back(b);
                if (replaced[b] != b) block.push_back(a);
                if (removable[a] && removable[b]) arc.insert(arc.end(), {{a, b}, {b, a}});
            }
            nextToDeleted[c] = std::move(block);
            chunkArcs[c] = std::move(arc);
        });
        std::vector<std::pair<int, int>> arcs;
        for (size_t c = 0; c < chunks; ++c) {
            for (int i : nextToDeleted[c]) blocked[size_t(i)] = 1;
            arcs.insert(arcs.end(), chunkArcs[c].begin(), chunkArcs[c].end());
        }
        std::sort(arcs.begin(), arcs.end());
        for (int i : display) {  // back to front
            if (blocked[size_t(i)] || !mesh.removable[size_t(i)]) continue;
            pruned[size_t(i)] = 1;
            for (auto k = std::lower_bound(arcs.begin(), arcs.end(), std::pair(i, -1)); k != arcs.end() && k->first == i; ++k)
                blocked[size_t(k->second)] = 1;
        }
    }
    stats.triangulateMs += msSince(t0);
    return plan;
}

void ImpressionistStrokeSet::reorder(Plan& plan, Moved& moved, std::vector<RemovedStroke>* removed,
                                     const ImpressionistShading* shading, ImpressionistUpdateStats& stats) {
    auto t0 = std::chrono::steady_clock::now();
    const size_t n = moved.centres.size();
    const std::vector<int>& rep = plan.rep;
    const auto goes = [&](int i) { return rep[size_t(i)] != i || (!plan.pruned.empty() && plan.pruned[size_t(i)]); };
    // The new strokes that stay, in the drawing order, get their ids; deleted new strokes never existed
    // for the caller: counted out of both.
    std::vector<ImpressionistStroke> born;
    for (int i : plan.display)
        if (i >= int(n) && !goes(i))
            born.push_back(makeStroke(nextId_++, plan.mesh.added[size_t(i) - n], params_, seed_));
    stats.triangulateMs += msSince(t0);
    if (shading) shadeStrokes(*shading, born, &stats);

    t0 = std::chrono::steady_clock::now();
    std::vector<ImpressionistStroke>& old = strokes_;
    // What advance() shaded is taken out as it was last painted.
    std::vector<ImpressionistStroke>& last = shading ? unshaded_ : old;
    std::vector<ImpressionistStroke> next;
    next.reserve(n + born.size());
    vertex_.clear();
    size_t nextBorn = 0;
    for (int i : plan.display) {
        if (goes(i)) {
            ++stats.deleted;
            if (removed && i < int(n)) {
                last_[lastIndex_[size_t(i)]].gone = true;
                moved.taken.emplace_back(lastIndex_[size_t(i)], std::move(last[size_t(i)]));
            }
            continue;
        }
        vertex_.push_back(plan.mesh.vertex[size_t(i)]);
        if (i < int(n)) {
            next.push_back(std::move(old[size_t(i)]));
        } else {
            next.push_back(std::move(born[nextBorn++]));
            ++stats.added;
        }
    }
    strokes_ = std::move(next);
    if (removed) {
        // In the last order, each after the nearest stroke before it that stays, from where it was.
        std::vector<std::pair<size_t, ImpressionistStroke>>& taken = moved.taken;
        std::sort(taken.begin(), taken.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
        std::optional<uint32_t> after;
        size_t nextTaken = 0;
        for (const LastPlace& place : last_) {
            if (!place.gone) {
                after = place.id;
                continue;
            }
            ImpressionistStroke& s = taken[nextTaken++].second;
            s.centre = place.centre;
            removed->push_back({std::move(s), after});
        }
    }
    ++frame_;
    stats.triangulateMs += msSince(t0);
}

ImpressionistShading ImpressionistStrokeSet::prepareShading(const cv::Mat& rgb8, ImpressionistUpdateStats* stats) const {
    ImpressionistShading sh;
    auto t0 = std::chrono::steady_clock::now();
    sh.colourSource = impressionistColourSource(rgb8);
    const cv::Mat intensity = impressionistIntensity(rgb8);
    if (stats) stats->colourMs += msSince(t0);
    t0 = std::chrono::steady_clock::now();
    if (!params_.constantAngle) sh.directions = orientationField(intensity, params_, params_.gradientFill, pullPush_);
    if (stats) stats->orientationMs += msSince(t0);
    t0 = std::chrono::steady_clock::now();
    if (params_.clip) sh.magnitude = clippingMagnitude(intensity, params_.clipBlurSigma);
    if (stats) stats->clippingMs += msSince(t0);
    return sh;
}

void ImpressionistStrokeSet::shade(const ImpressionistShading& sh, ImpressionistUpdateStats* stats) {
    shadeStrokes(sh, strokes_, stats);
}

void ImpressionistStrokeSet::shadeStrokes(const ImpressionistShading& sh, std::span<ImpressionistStroke> strokes,
                                          ImpressionistUpdateStats* stats) const {
    // §3.C last paragraph: colour and orientation re-sampled for the new frame with the stored deltas;
    // colour, heading and clipped reach follow the samples through running values (params.hpp: *Follow*).
    auto t0 = std::chrono::steady_clock::now();
    colourStrokes(strokes, sh.colourSource, {params_.colourFollow, params_.followWeight}, sh.colourCeiling);
    if (stats) stats->colourMs += msSince(t0);
    t0 = std::chrono::steady_clock::now();
    const Following heading{params_.angleFollowDeg * float(M_PI / 180.0), params_.followWeight};
    if (!params_.constantAngle && !sh.field.levels.empty())
        orientStrokes(strokes, sh.field, params_, heading);
    else
        orientStrokes(strokes, sh.directions, params_, heading);
    if (stats) stats->orientationMs += msSince(t0);
    t0 = std::chrono::steady_clock::now();
    clipStrokes(strokes, sh.magnitude, params_, {params_.clipFollowPx, params_.followWeight});
    if (stats) stats->clippingMs += msSince(t0);
}

}  // namespace impasto
