// Which input frames a command reads: `--range A:B`, frames [A, B) counted from 0 by their place in
// the clip (the first file of a pattern is frame 0 whatever its number).
#pragma once

#include <string>

namespace impasto {

class FrameSource;

struct FrameRange {
    int begin = 0;
    int end = -1;  // one past the last frame; -1: to the end of the clip

    bool whole() const { return begin == 0 && end < 0; }
    // The frames it holds in a clip of `frameCount` frames (-1 = unknown: -1 unless the range is bounded).
    int length(int frameCount) const;
};

// "A:B" (0 <= A < B) or "A:" (from A to the end). UsageError (exit 2) naming `option` otherwise:
// "invalid --range '5:3': expected A:B with 0 <= A < B".
FrameRange parseFrameRange(const std::string& text, const std::string& option = "--range");

// "12:24", or "12:" for a range to the end.
std::string toString(const FrameRange& range);

// Before any work: UsageError when a clip of a known `frameCount` does not reach the range,
// "--range 40:60 ends past the end of 'clip.mp4' (48 frames)".
void checkRangeInClip(const FrameRange& range, int frameCount, const std::string& clip,
                      const std::string& option = "--range");

// Reads past the frames before `first` (decoding a video, only counting the files of a sequence).
// Error when the clip ends first: "'clip.mp4' ended after 40 frames, before frame 44 (--range)".
void skipTo(FrameSource& source, int first, const std::string& option = "--range");

}  // namespace impasto
