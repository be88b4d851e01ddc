#include "support/gpu_test.hpp"

#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "io/frame_source.hpp"
#include "io/image_io.hpp"

namespace impasto::testing {

gpu::Context& validatedContext() {
    static gpu::Context ctx([] {
        gpu::ContextOptions o;
        o.validation = true;
        return o;
    }());
    return ctx;
}

void GpuTest::SetUp() {
    validatedContext();
    before_ = gpu::Context::validationMessageCount();
}

void GpuTest::TearDown() {
    EXPECT_EQ(gpu::Context::validationMessageCount() - before_, 0u)
        << "Vulkan validation reported messages during this test (printed on stderr)";
}

std::string photoPath(const std::string& name) {
    return "/usr/share/doc/opencv-doc/examples/data/" + name;
}

cv::Mat loadPhoto(const std::string& name, cv::Size size) {
    std::string path = photoPath(name);
    if (!std::filesystem::exists(path))
        throw std::runtime_error(path + " is missing: run tests/install_deps.sh (package opencv-doc)");
    cv::Mat rgb = readImageRgb8(path);
    if (size.area() > 0 && rgb.size() != size) {
        cv::Mat resized;
        cv::resize(rgb, resized, size, 0, 0, cv::INTER_AREA);
        return resized;
    }
    return rgb;
}

cv::Mat greyPhoto(const std::string& name, cv::Size size) {
    cv::Mat grey;
    cv::cvtColor(loadPhoto(name, size), grey, cv::COLOR_RGB2GRAY);
    return grey;
}

std::vector<cv::Mat> readClip(const std::string& path, int frames, cv::Size size) {
    auto source = FrameSource::open(path);
    std::vector<cv::Mat> out;
    cv::Mat f;
    while (int(out.size()) < frames && source->read(f)) {
        cv::Mat g;
        cv::resize(f, g, size, 0, 0, cv::INTER_AREA);
        out.push_back(g);
    }
    return out;
}

}  // namespace impasto::testing
