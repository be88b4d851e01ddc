// The GPU test fixture: one Context per test process with the Khronos validation layer and
// synchronization validation on, and the "validation canary": a test fails if any validation
// warning or error was reported while it ran.
#pragma once

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core/mat.hpp>

#include "gpu/context.hpp"

namespace impasto::testing {

gpu::Context& validatedContext();

class GpuTest : public ::testing::Test {
protected:
    void SetUp() override;
    void TearDown() override;
    gpu::Context& ctx() { return validatedContext(); }

private:
    uint64_t before_ = 0;
};

// A photo from Debian's opencv-doc (tests/install_deps.sh installs it), as RGB8, resized if asked.
cv::Mat loadPhoto(const std::string& name, cv::Size size = {});
// The same photo's luminance (CV_8UC1), as the trackers take it.
cv::Mat greyPhoto(const std::string& name, cv::Size size = {});
std::string photoPath(const std::string& name);
// The first `frames` frames of a clip (any input FrameSource opens: a file of opencv-doc's by photoPath,
// a video, a pattern), resized to `size` by area; fewer where the clip is shorter.
std::vector<cv::Mat> readClip(const std::string& path, int frames, cv::Size size);
// A test suite parameterised by photo file names names its tests by the photo without its extension.
inline std::string photoName(const ::testing::TestParamInfo<const char*>& info) {
    const std::string name = info.param;
    return name.substr(0, name.find('.'));
}

}  // namespace impasto::testing
