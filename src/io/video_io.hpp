// Clips in and out: FrameSource reads videos, image sequences, folders and stills as 8-bit RGB frames;
// FrameSink writes videos (atomically, with the input's sound when ffmpeg is installed) or sequences.
#pragma once

#include "io/frame_sink.hpp"
#include "io/frame_source.hpp"
#include "io/video_info.hpp"
