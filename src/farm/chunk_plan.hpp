// How a film is cut into chunks that paint in parallel: boundaries at the scene cuts where one is near
// (a cut needs no continuity), otherwise even splits whose chunk starts some frames early (the overlap),
// so that its strokes have settled by the time `impasto join` dissolves into it.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace impasto {

class FrameSource;

struct Chunk {
    int begin = 0, end = 0;  // the frames [begin, end) of the film this chunk delivers
    int first = 0;           // the first frame it paints: begin, or up to `overlap` frames before it

    int overlap() const { return begin - first; }
    bool operator==(const Chunk& o) const { return begin == o.begin && end == o.end && first == o.first; }
};

// Frames where a new shot starts (t > 0 whose colour histogram is further than `threshold` from frame
// t - 1's: the detector the painter repaints with). Reads the whole source; `progress(frames read)` is
// called now and then. Returns the frame count through `frames`.
std::vector<int> findSceneCuts(FrameSource& source, double threshold, int& frames,
                               const std::function<void(int)>& progress = {});

// `chunks` chunks of about frames / chunks frames each, covering [0, frames). A boundary moves to the
// nearest cut within a quarter of a chunk's length, and a chunk that starts at a cut (or at 0) has no
// overlap; every other starts `overlap` frames early, at most as early as the chunk before it begins, so
// no frame is painted by more than two chunks. Fewer chunks when the film has fewer frames.
// UsageError for chunks < 1, overlap < 0 or frames < 1.
std::vector<Chunk> planChunks(int frames, int chunks, int overlap, const std::vector<int>& cuts);

}  // namespace impasto
