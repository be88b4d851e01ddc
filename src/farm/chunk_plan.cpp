#include "farm/chunk_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include <opencv2/core/mat.hpp>

#include "base/error.hpp"
#include "frame/scene_cut.hpp"
#include "io/frame_source.hpp"

namespace impasto {

std::vector<int> findSceneCuts(FrameSource& source, double threshold, int& frames,
                               const std::function<void(int)>& progress) {
    std::vector<int> cuts;
    cv::Mat rgb, previous;
    frames = 0;
    while (source.read(rgb)) {
        cv::Mat histogram = SceneCutDetector::histogram(rgb);
        if (frames > 0 && SceneCutDetector::distance(histogram, previous) > threshold) cuts.push_back(frames);
        previous = histogram;
        ++frames;
        if (progress && frames % 25 == 0) progress(frames);
    }
    return cuts;
}

std::vector<Chunk> planChunks(int frames, int chunks, int overlap, const std::vector<int>& cuts) {
    if (frames < 1) throw UsageError("the film has no frames to plan");
    if (chunks < 1) throw UsageError("invalid --chunks " + std::to_string(chunks) + ": must be at least 1");
    if (overlap < 0) throw UsageError("invalid --overlap " + std::to_string(overlap) + ": must be 0 or more");
    chunks = std::min(chunks, frames);
    const double length = double(frames) / chunks;
    std::vector<int> starts{0};
    std::vector<bool> atCut{true};
    for (int k = 1; k < chunks; ++k) {
        const int ideal = int(std::lround(k * length));
        // The nearest cut within reach that keeps every chunk at least a frame long.
        const int lowest = starts.back() + 1, highest = frames - (chunks - k);
        int best = -1;
        for (int c : cuts)
            if (c >= lowest && c <= highest && std::abs(c - ideal) <= length / 4 &&
                (best < 0 || std::abs(c - ideal) < std::abs(best - ideal)))
                best = c;
        starts.push_back(best >= 0 ? best : std::clamp(ideal, lowest, highest));
        atCut.push_back(best >= 0);
    }
    std::vector<Chunk> plan;
    for (int k = 0; k < chunks; ++k) {
        Chunk c;
        c.begin = starts[size_t(k)];
        c.end = k + 1 < chunks ? starts[size_t(k) + 1] : frames;
        c.first = atCut[size_t(k)] ? c.begin : std::max(c.begin - overlap, plan.back().begin);
        plan.push_back(c);
    }
    return plan;
}

}  // namespace impasto
