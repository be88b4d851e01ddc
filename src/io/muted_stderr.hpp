// FFmpeg's decoders print their own complaints ("moov atom not found", "Invalid NAL unit size") for
// problems our errors already report in one line; this silences stderr around such calls.
#pragma once

namespace impasto {

// Sends stderr to /dev/null for its lifetime (process-wide: keep the scope to the library call).
// (image_io.cpp keeps a private twin named QuietStderr; the distinct name keeps the two apart.)
class MutedStderr {
public:
    MutedStderr();
    ~MutedStderr();
    MutedStderr(const MutedStderr&) = delete;
    MutedStderr& operator=(const MutedStderr&) = delete;

private:
    int saved_ = -1;
};

}  // namespace impasto
