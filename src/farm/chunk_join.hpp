// Joining chunks painted with `paint --range A:B --overlap W` into one film: every frame of the film
// comes from the one chunk that holds it, or, where two chunks hold it (the later one's overlap), from
// both, the later one's share growing frame by frame (a raised cosine) so that the change from one
// painting to the other is spread over the overlap instead of falling on one frame; given the input, the
// dissolve is as long as the two paintings' difference and their own flicker ask for.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace impasto {

// A chunk on disk: a printf pattern whose files are numbered with the film's frame numbers.
struct ChunkFiles {
    std::string pattern;
    int first = 0;  // the number of its first file
    int count = 0;  // files from `first` on without a gap

    int end() const { return first + count; }
};

// Error when the pattern is not one ("join reads chunks painted to image patterns ...") or no file matches.
ChunkFiles findChunkFiles(const std::string& pattern);

enum class Seam {
    Dissolve,  // the overlap cross-dissolves from the earlier chunk to the later one
    Cut,       // the earlier chunk to its last frame, then the later one (its overlap only settles it)
};

// How one frame of the film is made: from chunk `from`, or mixed with chunk `to` at weight `toWeight`.
struct JoinFrame {
    int from = 0;
    int to = -1;  // -1: `from` alone
    float toWeight = 0.f;
};

// One entry per frame of the film [0, frames): `frames` is the input's count, or -1 to take the chunks'
// end. The chunks in any order; they are sorted by their first frame. Error, before anything is written,
// when a frame is in no chunk ("frames 17-19 are in none of the chunks"), the chunks run past the film
// or stop short of it, or a frame is in more than two chunks.
std::vector<JoinFrame> planJoin(std::vector<ChunkFiles>& chunks, int frames, Seam seam);

// The frame the plan entry describes, from the two chunk frames (b empty when entry.to is -1).
cv::Mat joinedFrame(const JoinFrame& entry, const cv::Mat& a, const cv::Mat& b);

// A dissolve's spans in the plan: [first, end) where frames mix chunk `from` into chunk `to`.
struct DissolveSpan {
    int first = 0, end = 0, from = 0, to = 0;
};
std::vector<DissolveSpan> dissolveSpans(const std::vector<JoinFrame>& plan);

// The input's frames first - 1 ... end - 1 around a span (first ... for a span at frame 0), the earlier
// chunk's frames there, and the later chunk's frames first ... end - 1; all CV_8UC3 RGB of one size.
struct SpanFrames {
    std::vector<cv::Mat> input, earlier, later;
};

// How long a dissolve keeps the seam as steady as the chunks themselves. Mixing two paintings damps
// their own frame-to-frame flicker F (the earlier chunk's temporal warping error per frame over the
// span) by 2w(1 - w) F, and a raised cosine over L frames adds (pi / (L + 1))^2 w(1 - w) D, where D is
// the two paintings' difference (their frames' mean squared RGB distance): L + 1 = pi sqrt(D / 2F)
// balances the two at every frame. Shorter, the seam flickers; longer, the dissolve is calmer than the
// film around it. Clamped to [1, the span's length].
int balancedDissolveLength(const SpanFrames& frames);

// The dissolve of `span` over its last `length` frames only; before them, the earlier chunk alone (the
// later one only settles there).
void shortenDissolve(std::vector<JoinFrame>& plan, const DissolveSpan& span, int length);

}  // namespace impasto
