// FFmpeg's log, taken over from its default of printing to stderr: decoders run on their own threads and
// print whenever they meet damage, which no muting around a call can catch, and what they say is how a
// damaged file is told from one whose container merely estimated its length.
#pragma once

#include <cstdint>
#include <string>

namespace impasto::ffmpeg_log {

// Routes FFmpeg's messages here (av_log_set_callback of the libavutil that OpenCV's FFmpeg backend
// loaded): errors and worse are kept, the rest dropped; nothing is printed. Safe to call again (OpenCV
// may set its own log up when it opens its first file). Without libavutil in the process, FFmpeg's
// messages go where they went and firstSince finds none.
void install();

// The count of errors kept so far; firstSince(mark()) is then the first one after this point.
uint64_t mark();

// The first error FFmpeg reported after `mark`, as one line without its "[mjpeg @ 0x..] " prefix;
// "" when there was none. Process-wide: an encoder's error counts too.
std::string firstSince(uint64_t mark);

}  // namespace impasto::ffmpeg_log
