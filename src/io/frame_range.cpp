#include "io/frame_range.hpp"

#include <cerrno>
#include <climits>
#include <cstdlib>

#include "base/error.hpp"
#include "io/frame_source.hpp"

namespace impasto {
namespace {

// A whole non-negative decimal number, nothing else: "12" yes, "", "-1", "1e3", "12x" no.
bool parseCount(const std::string& text, int& value) {
    if (text.empty() || text.size() > 9) return false;
    for (char c : text)
        if (c < '0' || c > '9') return false;
    value = std::atoi(text.c_str());
    return true;
}

}  // namespace

int FrameRange::length(int frameCount) const {
    const int stop = end >= 0 ? end : frameCount;
    return stop < 0 ? -1 : stop - begin;
}

FrameRange parseFrameRange(const std::string& text, const std::string& option) {
    const std::string why = "invalid " + option + " '" + text + "': expected A:B with 0 <= A < B (frames [A, B), from 0)";
    const size_t colon = text.find(':');
    if (colon == std::string::npos) throw UsageError(why);
    FrameRange r;
    if (!parseCount(text.substr(0, colon), r.begin)) throw UsageError(why);
    const std::string end = text.substr(colon + 1);
    if (!end.empty() && (!parseCount(end, r.end) || r.end <= r.begin)) throw UsageError(why);
    return r;
}

std::string toString(const FrameRange& range) {
    return std::to_string(range.begin) + ":" + (range.end >= 0 ? std::to_string(range.end) : "");
}

void checkRangeInClip(const FrameRange& range, int frameCount, const std::string& clip, const std::string& option) {
    if (frameCount <= 0 || range.whole()) return;
    const std::string count = " the end of '" + clip + "' (" + std::to_string(frameCount) +
                              (frameCount == 1 ? " frame)" : " frames)");
    if (range.begin >= frameCount)
        throw UsageError(option + " " + toString(range) + " starts past" + count);
    if (range.end > frameCount) throw UsageError(option + " " + toString(range) + " ends past" + count);
}

void skipTo(FrameSource& source, int first, const std::string& option) {
    const int skipped = source.skip(first - source.framesRead());
    if (source.framesRead() < first)
        throw Error("'" + source.info().path + "' ended after " + std::to_string(skipped) + " frames, before frame " +
                    std::to_string(first) + " (" + option + ")");
}

}  // namespace impasto
