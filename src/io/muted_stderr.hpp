// Codec libraries print their own complaints (FFmpeg's "moov atom not found", libpng's "libpng
// error: ...") for problems our errors already report in one line; this silences stderr around such calls.
#pragma once

namespace impasto {

// Sends stderr to /dev/null for its lifetime (process-wide: keep the scope to the library call).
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
