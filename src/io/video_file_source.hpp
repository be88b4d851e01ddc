// The FrameSource for video files (internal to src/io; everyone else goes through FrameSource::open).
#pragma once

#include <memory>
#include <string>

#include "io/frame_source.hpp"

namespace impasto {

std::unique_ptr<FrameSource> openVideoFile(const std::string& path);

}  // namespace impasto
