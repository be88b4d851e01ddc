#include "farm/chunk_join.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

#include "base/error.hpp"
#include "eval/temporal_error.hpp"
#include "io/image_sequence.hpp"
#include "io/video_info.hpp"

namespace impasto {

namespace {

constexpr double kPi = 3.14159265358979323846;

// The j-th of `length` dissolve frames: see planJoin.
float dissolveWeight(int j, int length) {
    return float(0.5 - 0.5 * std::cos(kPi * double(j + 1) / double(length + 1)));
}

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
            // for the other in the same proportion at every frame, so at the length
            // balancedDissolveLength picks each frame of the dissolve flickers about as much as a frame of
            // one chunk (a straight line makes its ends the unsteadiest frames and its middle calmer).
            if (seam == Seam::Cut) continue;
            f.to = int(k);
            f.toWeight = dissolveWeight(t - c.first, overlap);
        }
    }
    for (int t = 0; t < frames; ++t) {
        if (holders[size_t(t)] > 0) continue;
        int last = t;
        while (last + 1 < frames && holders[size_t(last) + 1] == 0) ++last;
        throw Error(frameSpan(t, last) + " of the film (" + std::to_string(frames) + " frames) " +
                    (t == last ? "is" : "are") + " in none of the chunks: paint them first (or run the farm again)");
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

std::vector<DissolveSpan> dissolveSpans(const std::vector<JoinFrame>& plan) {
    std::vector<DissolveSpan> spans;
    for (size_t t = 0; t < plan.size(); ++t) {
        if (plan[t].to < 0) continue;
        if (spans.empty() || spans.back().end != int(t) || spans.back().to != plan[t].to)
            spans.push_back({int(t), int(t), plan[t].from, plan[t].to});
        spans.back().end = int(t) + 1;
    }
    return spans;
}

int balancedDissolveLength(const SpanFrames& frames) {
    const int length = int(frames.later.size());
    const size_t before = frames.earlier.size() - frames.later.size();  // 1, or 0 for a span at frame 0
    if (length < 1 || frames.input.size() != frames.earlier.size() || before > 1 || frames.earlier.size() < 2)
        throw Error("internal error: a dissolve span's frames do not line up");
    TemporalErrorMeter meter;
    for (size_t i = 0; i < frames.input.size(); ++i) meter.add(frames.input[i], frames.earlier[i]);
    const double flicker = meter.result().error;
    double difference = 0;
    for (int j = 0; j < length; ++j) {
        cv::Mat a, b, d;
        frames.earlier[size_t(j) + before].convertTo(a, CV_32FC3, 1.0 / 255.0);
        frames.later[size_t(j)].convertTo(b, CV_32FC3, 1.0 / 255.0);
        cv::subtract(a, b, d);
        const cv::Scalar squared = cv::mean(d.mul(d));
        difference += (squared[0] + squared[1] + squared[2]) / length;
    }
    if (!(flicker > 0)) return length;  // a still painting: any change shows, so as long as it can be
    const int balanced = int(std::ceil(kPi * std::sqrt(difference / (2.0 * flicker)))) - 1;
    return std::clamp(balanced, 1, length);
}

void shortenDissolve(std::vector<JoinFrame>& plan, const DissolveSpan& span, int length) {
    const int settle = span.end - span.first - length;
    for (int t = span.first; t < span.end; ++t) {
        JoinFrame& f = plan[size_t(t)];
        const int j = t - span.first - settle;
        f.to = j < 0 ? -1 : span.to;
        f.toWeight = j < 0 ? 0.f : dissolveWeight(j, length);
    }
}

}  // namespace impasto
