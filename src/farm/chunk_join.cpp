#include "farm/chunk_join.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

#include "base/error.hpp"
#include "io/image_sequence.hpp"
#include "io/video_info.hpp"

namespace impasto {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string frameSpan(int first, int last) {
    return first == last ? "frame " + std::to_string(first)
                         : "frames " + std::to_string(first) + "-" + std::to_string(last);
}

}  // namespace

ChunkFiles findChunkFiles(const std::string& pattern) {
    if (!isSequencePattern(pattern))
        throw UsageError("chunk '" + pattern + "' is not an image pattern: join reads chunks painted with "
                         "`impasto paint IN 'chunk/f_%06d.png' --range A:B`, whose files keep the frame numbers");
    ChunkFiles c;
    c.pattern = pattern;
    c.count = int(listSequenceFrames(pattern, &c.first).size());
    return c;
}

std::vector<JoinFrame> planJoin(std::vector<ChunkFiles>& chunks, int frames, Seam seam) {
    if (chunks.empty()) throw UsageError("no chunks to join");
    std::sort(chunks.begin(), chunks.end(), [](const ChunkFiles& a, const ChunkFiles& b) {
        return a.first != b.first ? a.first < b.first : a.end() < b.end();
    });
    int end = 0;
    for (const ChunkFiles& c : chunks) end = std::max(end, c.end());
    if (frames < 0) frames = end;
    if (end > frames)
        throw Error("chunk '" + chunks.back().pattern + "' runs to frame " + std::to_string(end - 1) +
                    ", past the film's last frame " + std::to_string(frames - 1));
    std::vector<JoinFrame> plan(static_cast<size_t>(frames));
    std::vector<int> holders(static_cast<size_t>(frames), 0);
    for (size_t k = 0; k < chunks.size(); ++k) {
        const ChunkFiles& c = chunks[k];
        // Where this chunk overlaps the one before, the earlier chunk's last frame ends the overlap.
        const int overlapEnd = k > 0 ? std::min(chunks[k - 1].end(), c.end()) : c.first;
        const int overlap = std::max(0, overlapEnd - c.first);
        for (int t = c.first; t < c.end(); ++t) {
            JoinFrame& f = plan[size_t(t)];
            if (++holders[size_t(t)] > 2)
                throw Error(frameSpan(t, t) + " is in more than two chunks (" + c.pattern + " and two before it)");
            if (holders[size_t(t)] == 1) {
                f.from = int(k);
                continue;
            }
            // A raised cosine over s = (j + 1) / (overlap + 1) for the overlap's j-th frame, so neither end
            // repeats a frame of either chunk. Frame to frame, a mix changes by the two paintings' own
            // changes, weighted ((1 - w)^2 + w^2 of their flicker, less than either alone), plus
            // dw^2 |later - earlier|^2; the cosine's steps, dw proportional to sqrt(w (1 - w)), trade one
            // for the other equally, so every frame of the dissolve flickers about as much as a frame
            // of one chunk (a straight line makes its ends the unsteadiest frames and its middle calmer).
            const int j = t - c.first;
            if (seam == Seam::Cut) continue;
            const double s = double(j + 1) / double(overlap + 1);
            f.to = int(k);
            f.toWeight = float(0.5 - 0.5 * std::cos(kPi * s));
        }
    }
    for (int t = 0; t < frames; ++t) {
        if (holders[size_t(t)] > 0) continue;
        int last = t;
        while (last + 1 < frames && holders[size_t(last) + 1] == 0) ++last;
        throw Error(frameSpan(t, last) + " of the film (" + std::to_string(frames) +
                    " frames) are in none of the chunks: paint them first (or run the farm again)");
    }
    return plan;
}

cv::Mat joinedFrame(const JoinFrame& entry, const cv::Mat& a, const cv::Mat& b) {
    if (entry.to < 0) return a;
    if (a.size() != b.size() || a.type() != b.type())
        throw Error("cannot dissolve between chunks of different frame sizes");
    cv::Mat mixed;
    cv::addWeighted(a, 1.0 - double(entry.toWeight), b, double(entry.toWeight), 0.0, mixed);
    return mixed;
}

}  // namespace impasto
