// Bilinear reads of float images at subpixel positions, shared by the impressionist stages
// (Litwinowicz 1997 samples colour, gradients, Sobel values and flow bilinearly throughout).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <glm/vec2.hpp>
#include <opencv2/core/mat.hpp>

namespace impasto {

// The impressionist stages colour, orient and clip each stroke on its own, so the threads share the
// strokes out in chunks of this many (forEachItem, parallel_tasks.hpp).
constexpr size_t kStrokesPerTask = 8192;

// Position px has its origin at the top-left corner of pixel (0,0), so pixel centres are at i + 0.5;
// reads beyond the border repeat the border. `T` is the element type: float, cv::Vec2f, cv::Vec3f;
// `R` what it is read as and weighted in (an 8-bit cv::Vec3b read as cv::Vec3f gives what the image
// converted to float first would, without converting every pixel).
template <class T, class R = T>
R sampleBilinear(const cv::Mat& image, glm::vec2 px) {
    const float fx = std::clamp(px.x - 0.5f, 0.f, float(image.cols - 1));
    const float fy = std::clamp(px.y - 0.5f, 0.f, float(image.rows - 1));
    const int x0 = int(fx), y0 = int(fy);
    const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
    const float ax = fx - float(x0), ay = fy - float(y0);
    const T* r0 = image.ptr<T>(y0);
    const T* r1 = image.ptr<T>(y1);
    const R top = R(r0[x0]) * (1.f - ax) + R(r0[x1]) * ax;
    const R bottom = R(r1[x0]) * (1.f - ax) + R(r1[x1]) * ax;
    return top * (1.f - ay) + bottom * ay;
}

}  // namespace impasto
