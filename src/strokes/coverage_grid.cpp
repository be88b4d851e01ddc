#include "strokes/coverage_grid.hpp"

#include <immintrin.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>

#include "base/cpu_features.hpp"
#include "base/float_to_int.hpp"

namespace impasto {
namespace {

// Cell centres along one axis (of the in-image part of each cell) and the layer cell holding each.
void axis(int imagePx, float cellPx, float layerCellPx, int layerCount, std::vector<float>& centre,
          std::vector<int>& layerOf) {
    int n = std::max(1, int(std::ceil(float(imagePx) / cellPx)));
    centre.resize(size_t(n));
    layerOf.resize(size_t(n));
    for (int i = 0; i < n; ++i) {
        float lo = float(i) * cellPx, hi = std::min(float(i + 1) * cellPx, float(imagePx));
        centre[size_t(i)] = 0.5f * (lo + hi);
        layerOf[size_t(i)] = std::clamp(int(centre[size_t(i)] / layerCellPx), 0, layerCount - 1);
    }
}

// kWordCells marks (each 0 or 1) as one word, the first in the lowest byte. The marks end in
// kWordCells - 1 bytes of padding, so that a row's last cells can be read so too.
static_assert(std::endian::native == std::endian::little);
constexpr int kWordCells = 8;
constexpr uint64_t kEveryByte = 0x0101010101010101u;
uint64_t wordAt(const uint8_t* marks) {
    uint64_t w;
    std::memcpy(&w, marks, sizeof w);
    return w;
}

}  // namespace

CoverageGrid::CoverageGrid(int imageWidth, int imageHeight, float cellPx, float layerCellPx)
    : cellPx_(cellPx) {
    layerWidth_ = std::max(1, int(std::ceil(float(imageWidth) / layerCellPx)));
    layerHeight_ = std::max(1, int(std::ceil(float(imageHeight) / layerCellPx)));
    axis(imageWidth, cellPx, layerCellPx, layerWidth_, centreX_, layerOfX_);
    axis(imageHeight, cellPx, layerCellPx, layerHeight_, centreY_, layerOfY_);
    width_ = int(centreX_.size());
    height_ = int(centreY_.size());
    centreX_.resize(size_t(width_) + kWordCells - 1, 0.f);  // read eight at a time, as the marks are
    marks_.assign(size_t(width_) * size_t(height_) + kWordCells - 1, 0);
    layerMarked_.assign(size_t(layerWidth_) * size_t(layerHeight_), 0);
    // Coverage cells per layer cell: the product of the counts along each axis.
    std::vector<uint32_t> perColumn(size_t(layerWidth_), 0), perRow(size_t(layerHeight_), 0);
    for (int x = 0; x < width_; ++x) ++perColumn[size_t(layerOfX_[size_t(x)])];
    for (int y = 0; y < height_; ++y) ++perRow[size_t(layerOfY_[size_t(y)])];
    layerTotal_.resize(layerMarked_.size());
    for (int ly = 0; ly < layerHeight_; ++ly)
        for (int lx = 0; lx < layerWidth_; ++lx)
            layerTotal_[size_t(ly) * size_t(layerWidth_) + size_t(lx)] = perRow[size_t(ly)] * perColumn[size_t(lx)];
}

bool CoverageGrid::markedAt(glm::vec2 px) const {
    int x = std::clamp(floorToInt(px.x / cellPx_), 0, width_ - 1);
    int y = std::clamp(floorToInt(px.y / cellPx_), 0, height_ - 1);
    return marked(x, y);
}

int CoverageGrid::nextUnmarked(int x, int y) const {
    const uint8_t* row = marks_.data() + index(0, y);
    for (; x < width_; x += kWordCells)
        if (const uint64_t unmarked = ~wordAt(row + x) & kEveryByte; unmarked != 0)
            return std::min(width_, x + std::countr_zero(unmarked) / 8);
    return width_;
}

float CoverageGrid::layerCellPainted(int lx, int ly) const {
    size_t i = size_t(ly) * size_t(layerWidth_) + size_t(lx);
    return layerTotal_[i] == 0 ? 1.f : float(layerMarked_[i]) / float(layerTotal_[i]);
}

void CoverageGrid::mark(int x, int y) {
    uint8_t& m = marks_[index(x, y)];
    if (m) return;
    m = 1;
    ++markedCount_;
    ++layerMarked_[size_t(layerOfY_[size_t(y)]) * size_t(layerWidth_) + size_t(layerOfX_[size_t(x)])];
}

void CoverageGrid::markSegment(glm::vec2 a, glm::vec2 b, float radius) {
    const glm::vec2 ab = b - a;
    const float len2 = glm::dot(ab, ab);
    const Reach reach{a, ab, len2 > 0.f ? 1.f / len2 : 0.f, radius * radius};
    // The cells whose centre can be within reach: the segment's box widened by the radius. Cell
    // centres sit near (i + 0.5) cellPx (the cut border cell's a little lower), and the floor/ceil give
    // a cell of slack either way (which also absorbs the rounding of a multiplication by the
    // reciprocal, unlike the cell test). Segments are short beside the stroke's width, so clipping a
    // diagonal one's columns row by row costs more than the cells it saves.
    const float perCell = 1.f / cellPx_;
    const Box box{std::max(0, floorToInt((std::min(a.x, b.x) - radius) * perCell - 0.5f)),
                  std::min(width_ - 1, ceilToInt((std::max(a.x, b.x) + radius) * perCell - 0.5f)),
                  std::max(0, floorToInt((std::min(a.y, b.y) - radius) * perCell - 0.5f)),
                  std::min(height_ - 1, ceilToInt((std::max(a.y, b.y) + radius) * perCell - 0.5f))};
    if (box.x0 > box.x1 || box.y0 > box.y1) return;
    hasAvx2() ? markBoxAvx2(reach, box) : markBox(reach, box);
}

// The cell test is glm::dot(c - a, ab) and glm::dot(d, d) written out, with what is fixed along the
// row taken out of the loop: the same operations in the same order on both paths, which therefore
// mark the same cells.
void CoverageGrid::markBox(const Reach& reach, const Box& box) {
    const glm::vec2 a = reach.a, ab = reach.ab;
    for (int y = box.y0; y <= box.y1; ++y) {
        const float cy = centreY_[size_t(y)];
        uint8_t* row = marks_.data() + index(0, y);
        uint32_t* layerRow = layerMarked_.data() + size_t(layerOfY_[size_t(y)]) * size_t(layerWidth_);
        const float rowDot = (cy - a.y) * ab.y;
        for (int x = box.x0; x <= box.x1; x += kWordCells) {
            // The unmarked cells of eight at once: where strokes overlap most are marked already.
            uint64_t unmarked = ~wordAt(row + x) & kEveryByte;
            if (const int n = box.x1 - x + 1; n < kWordCells) unmarked &= kEveryByte >> (8 * (kWordCells - n));
            for (; unmarked != 0; unmarked &= unmarked - 1) {
                const int i = x + std::countr_zero(unmarked) / 8;
                const float cx = centreX_[size_t(i)];
                const float t = std::clamp(((cx - a.x) * ab.x + rowDot) * reach.inv, 0.f, 1.f);
                const float dx = cx - (a.x + t * ab.x), dy = cy - (a.y + t * ab.y);
                if (dx * dx + dy * dy <= reach.r2) {
                    row[i] = 1;
                    ++markedCount_;
                    ++layerRow[layerOfX_[size_t(i)]];
                }
            }
        }
    }
}

// Eight cells a vector: the lanes' multiplications and additions are markBox's one by one (AVX2
// alone, no FMA to fuse them), and the clamp is std::clamp's two comparisons in its order.
[[gnu::target("avx2")]] void CoverageGrid::markBoxAvx2(const Reach& reach, const Box& box) {
    const __m256 ax = _mm256_set1_ps(reach.a.x), ay = _mm256_set1_ps(reach.a.y);
    const __m256 abx = _mm256_set1_ps(reach.ab.x), aby = _mm256_set1_ps(reach.ab.y);
    const __m256 inv = _mm256_set1_ps(reach.inv), r2 = _mm256_set1_ps(reach.r2);
    const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.f);
    for (int y = box.y0; y <= box.y1; ++y) {
        const float cyScalar = centreY_[size_t(y)];
        const __m256 cy = _mm256_set1_ps(cyScalar);
        const __m256 rowDot = _mm256_set1_ps((cyScalar - reach.a.y) * reach.ab.y);
        uint8_t* row = marks_.data() + index(0, y);
        uint32_t* layerRow = layerMarked_.data() + size_t(layerOfY_[size_t(y)]) * size_t(layerWidth_);
        for (int x = box.x0; x <= box.x1; x += kWordCells) {
            const uint64_t word = wordAt(row + x);
            uint64_t unmarked = ~word & kEveryByte;
            if (const int n = box.x1 - x + 1; n < kWordCells) unmarked &= kEveryByte >> (8 * (kWordCells - n));
            if (unmarked == 0) continue;
            const __m256 cx = _mm256_loadu_ps(centreX_.data() + x);
            __m256 t = _mm256_mul_ps(_mm256_add_ps(_mm256_mul_ps(_mm256_sub_ps(cx, ax), abx), rowDot), inv);
            t = _mm256_blendv_ps(t, zero, _mm256_cmp_ps(t, zero, _CMP_LT_OQ));
            t = _mm256_blendv_ps(t, one, _mm256_cmp_ps(one, t, _CMP_LT_OQ));
            const __m256 dx = _mm256_sub_ps(cx, _mm256_add_ps(ax, _mm256_mul_ps(t, abx)));
            const __m256 dy = _mm256_sub_ps(cy, _mm256_add_ps(ay, _mm256_mul_ps(t, aby)));
            const __m256 within = _mm256_cmp_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)), r2, _CMP_LE_OQ);
            // The eight lanes' all-ones or zeros as eight bytes, in order, then one bit a byte.
            const __m128i lanes = _mm_packs_epi32(_mm256_castsi256_si128(_mm256_castps_si256(within)),
                                                  _mm256_extracti128_si256(_mm256_castps_si256(within), 1));
            const uint64_t fresh = uint64_t(_mm_cvtsi128_si64(_mm_packs_epi16(lanes, lanes))) & unmarked;
            if (fresh == 0) continue;
            const uint64_t marked = word | fresh;
            std::memcpy(row + x, &marked, sizeof marked);
            markedCount_ += size_t(std::popcount(fresh));
            for (uint64_t f = fresh; f != 0; f &= f - 1) ++layerRow[layerOfX_[size_t(x + std::countr_zero(f) / 8)]];
        }
    }
}

void CoverageGrid::markDisc(glm::vec2 centre, float radius) { markSegment(centre, centre, radius); }

}  // namespace impasto
