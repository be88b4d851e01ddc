// The tensor field as the CPU sees it after readback: a dense pyramid of region tensors plus the
// detail class of every layer region. Plain data and lookups, no Vulkan.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>

#include "base/params.hpp"

namespace impasto {

// Where a region's tensor came from (the pull-push steps of Chen 2011 §3.1); matches the w
// component written by shaders/comp/pyramid_*.comp.
enum class TensorSource : uint8_t { None = 0, Edges = 1, Fill = 2, Pull = 3, Push = 4 };

// One pyramid level: a tensor (a, b) = P (cos 2θ, sin 2θ) per region (Chen 2011 eq. 5; the matrix
// [a b; b -a] is symmetric and traceless, so two numbers hold it). θ is the gradient angle.
struct TensorLevel {
    int width = 0, height = 0;  // in regions
    float regionPx = 1.f;       // side of one region in image pixels
    std::vector<glm::vec2> tensor;
    std::vector<TensorSource> source;  // how each region got its tensor

    glm::vec2 at(int x, int y) const { return tensor[size_t(y) * width + x]; }
    // Bilinear tensor at an image position (pixels, origin at the top-left corner of pixel 0,0).
    glm::vec2 tensorAt(glm::vec2 px) const;
    // Starts the reads tensorAt(px) makes (the first region of each of its two rows), for a caller that
    // reads at scattered places and knows where it reads next.
    void prefetch(glm::vec2 px) const;
};

struct TensorPyramid {
    int imageWidth = 0, imageHeight = 0;
    std::vector<TensorLevel> levels;  // 0 = finest (regions of FieldParams::regionPx), last = 1x1

    // The level `index` clamped to those there are (of which there must be one).
    const TensorLevel& level(int index) const {
        return levels[size_t(std::clamp(index, 0, int(levels.size()) - 1))];
    }
    // Bilinear tensor at an image position (pixels, origin at the top-left corner of pixel 0,0).
    glm::vec2 tensorAt(int index, glm::vec2 px) const { return level(index).tensorAt(px); }
    // Unit vector along the edges (normal to the gradient) at px; the sign is arbitrary.
    glm::vec2 strokeDirection(int index, glm::vec2 px) const;
};

// The unit vector at half the angle of a doubled-angle vector v = r (cos 2θ, sin 2θ): θ in (-90, 90]
// degrees as atan2(v.y, v.x) / 2 gives it, without the arc tangent, sine and cosine. (1, 0) where v is 0.
glm::vec2 halfAngleDirection(glm::vec2 v);

// Unit vector along the edges for a tensor (a, b): the major eigenvector is the gradient direction
// θ = atan2(b, a) / 2; strokes run at θ + 90°. A zero tensor gives (1, 0).
glm::vec2 strokeDirectionOf(glm::vec2 tensor);

// Detail class of each region of one layer's grid (regions of LayerParams::cellPx).
struct DetailMap {
    int width = 0, height = 0;
    float cellPx = 1.f;
    std::vector<DetailClass> cls;
    std::vector<float> meanMagnitude;  // mean Sobel magnitude P over the region's pixels

    DetailClass at(int x, int y) const { return cls[size_t(y) * width + x]; }
    DetailClass atPixel(glm::vec2 px) const {
        return at(std::clamp(int(px.x / cellPx), 0, width - 1), std::clamp(int(px.y / cellPx), 0, height - 1));
    }
    // Mean edge magnitude interpolated bilinearly between region centres: smooth as content moves.
    float magnitudeAt(glm::vec2 px) const;
};

// One layer's detail map from its regions' sums of P, row by row, `stride` floats apart: regions of
// cellPx over a width x height frame, those at the right and bottom sides averaged over the pixels
// they have, and classed by FieldParams::detailMiddle and detailHigh.
DetailMap detailMapFromSums(const float* sums, size_t stride, uint32_t width, uint32_t height, uint32_t cellPx,
                            const FieldParams& params);

}  // namespace impasto
