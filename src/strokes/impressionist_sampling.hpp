// Bilinear reads of float images at subpixel positions, shared by the impressionist stages
// (Litwinowicz 1997 samples colour, gradients, Sobel values and flow bilinearly throughout).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <glm/vec2.hpp>
#include <opencv2/core/mat.hpp>

#include "base/cpu_features.hpp"

namespace impasto {

// The impressionist stages colour, orient and clip each stroke on its own, so the threads share the
// strokes out in chunks of this many (forEachItem, parallel_tasks.hpp).
constexpr size_t kStrokesPerTask = 8192;

// Position px has its origin at the top-left corner of pixel (0,0), so pixel centres are at i + 0.5;
// reads beyond the border repeat the border. `T` is the element type: float, cv::Vec2f, cv::Vec3f;
// `R` what it is read as and weighted in (an 8-bit cv::Vec3b read as cv::Vec3f gives what the image
// converted to float first would, without converting every pixel). The image's size and rows are looked
// up once, for a caller that reads one image many times (a stroke's clipping walks it step by step).
template <class T, class R = T>
class BilinearReader {
public:
    explicit BilinearReader(const cv::Mat& image)
        : data_(image.data), step_(image.step[0]), last_(image.cols - 1, image.rows - 1) {}

    R operator()(glm::vec2 px) const {
        const glm::vec2 f = corner(px);
        const int x0 = int(f.x), y0 = int(f.y);
        const int x1 = std::min(x0 + 1, last_.x), y1 = std::min(y0 + 1, last_.y);
        const float ax = f.x - float(x0), ay = f.y - float(y0);
        const T* r0 = reinterpret_cast<const T*>(data_ + step_ * size_t(y0));
        const T* r1 = reinterpret_cast<const T*>(data_ + step_ * size_t(y1));
        const R top = R(r0[x0]) * (1.f - ax) + R(r0[x1]) * ax;
        const R bottom = R(r1[x0]) * (1.f - ax) + R(r1[x1]) * ax;
        return top * (1.f - ay) + bottom * ay;
    }

    // Starts the reads of the texels at px (the first of each row's two), for a caller that reads at
    // scattered places and knows where it reads next (forEachItem's `ahead`).
    void prefetch(glm::vec2 px) const {
        const glm::vec2 f = corner(px);
        const int x0 = int(f.x), y0 = int(f.y);
        const uchar* r0 = data_ + step_ * size_t(y0) + sizeof(T) * size_t(x0);
        prefetchLine(r0);
        prefetchLine(y0 < last_.y ? r0 + step_ : r0);
    }

private:
    // px as a position in texels, clamped to the image: its whole part the top-left texel, its fraction
    // the weights.
    glm::vec2 corner(glm::vec2 px) const {
        return {std::clamp(px.x - 0.5f, 0.f, float(last_.x)), std::clamp(px.y - 0.5f, 0.f, float(last_.y))};
    }

    const uchar* data_;
    size_t step_;
    glm::ivec2 last_;  // the last column and row
};

template <class T, class R = T>
R sampleBilinear(const cv::Mat& image, glm::vec2 px) {
    return BilinearReader<T, R>(image)(px);
}

}  // namespace impasto
