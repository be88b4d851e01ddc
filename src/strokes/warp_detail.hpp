// What the two anchor warps (nearest_match_warp.cpp, and the mesh of anchor_warp.cpp) share: the
// argument checks and the cases that need no triangle, and the chunks in which threads take anchors.
#pragma once

#include <algorithm>
#include <optional>
#include <vector>

#include <glm/vec2.hpp>

#include "strokes/anchor_warp.hpp"
#include "strokes/parallel_tasks.hpp"

namespace impasto::warp_detail {

// Checks the arguments and handles what needs no triangle: nullopt where triangles are to be found.
std::optional<std::vector<glm::vec2>> warpWithoutTriangles(const std::vector<glm::vec2>& anchors,
                                                           const FeatureMatches& m, WarpStats& s,
                                                           const WarpParams& params);

// Threads take anchors in chunks of this many.
constexpr size_t kAnchorsPerChunk = 2048;

inline size_t anchorChunks(size_t anchors) { return (anchors + kAnchorsPerChunk - 1) / kAnchorsPerChunk; }

// fn(chunk, begin, end) for each chunk of kAnchorsPerChunk of `anchors`, on as many threads as give
// each at least `perThread`. Every anchor is moved on its own, so the threads take chunks as they come
// free (a thread the system holds up delays no fixed share); each chunk writes its own slots and
// counts, so the result never depends on the threads.
template <class Fn>
void forEachAnchorChunk(size_t anchors, size_t perThread, Fn&& fn) {
    forEachTask(anchorChunks(anchors), workerCount(anchors, perThread), [&](size_t chunk) {
        fn(chunk, chunk * kAnchorsPerChunk, std::min(anchors, (chunk + 1) * kAnchorsPerChunk));
    });
}

}  // namespace impasto::warp_detail
