#include "track/lucas_kanade.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <type_traits>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "base/cpu_features.hpp"
#include "base/error.hpp"

namespace impasto {
namespace {

// OpenCV's fixed point: bilinear weights of 14 bits; an image sample keeps 5 fractional bits (32 times
// the intensity, the scale of Scharr's derivatives), a derivative sample none. Sums of their products
// are the tensor and the mismatch in OpenCV's units times 2^20.
constexpr int kWeightBits = 14;
template <class Src>
constexpr int kShift = std::is_same_v<Src, uint8_t> ? kWeightBits - 5 : kWeightBits;
constexpr float kSumScale = 1.f / float(1 << 20);

// A window row is held in whole AVX2 vectors of sixteen 16-bit values.
int patchStride(int window) { return (window + 15) / 16 * 16; }

struct Bilinear {
    int x = 0, y = 0;                        // top-left sample, in padded coordinates
    int w00 = 0, w01 = 0, w10 = 0, w11 = 0;  // summing to 1 << kWeightBits
};

// The window's top-left corner `p` (level coordinates); false when OpenCV would call it out of the image.
bool locate(cv::Point2f p, const cv::Size& size, int window, int border, Bilinear& b) {
    const int ix = int(std::floor(p.x)), iy = int(std::floor(p.y));
    if (ix < -window || ix >= size.width || iy < -window || iy >= size.height) return false;
    const float a = p.x - float(ix), c = p.y - float(iy), one = float(1 << kWeightBits);
    b.x = ix + border;
    b.y = iy + border;
    b.w00 = cvRound((1.f - a) * (1.f - c) * one);
    b.w01 = cvRound(a * (1.f - c) * one);
    b.w10 = cvRound((1.f - a) * c * one);
    b.w11 = (1 << kWeightBits) - b.w00 - b.w01 - b.w10;
    return true;
}

template <class Src>
const Src* windowRow(const cv::Mat& plane, const Bilinear& b, int y) {
    return plane.ptr<Src>(b.y + y) + b.x;
}

// The window's sums of a sample times Ix and times Iy, exact.
struct Dots {
    int64_t x = 0, y = 0;
};

// Any x86-64: one sample at a time, the arithmetic the vectors below repeat to the bit.
template <class Src>
int sample(const Src* r0, const Src* r1, const Bilinear& b, int x) {
    return (r0[x] * b.w00 + r0[x + 1] * b.w01 + r1[x] * b.w10 + r1[x + 1] * b.w11 + (1 << (kShift<Src> - 1))) >>
           kShift<Src>;
}

void sampleWindowPortable(const cv::Mat& plane, const Bilinear& b, int window, int stride, int16_t* out) {
    for (int y = 0; y < window; ++y) {
        const int16_t* r0 = windowRow<int16_t>(plane, b, y);
        const int16_t* r1 = windowRow<int16_t>(plane, b, y + 1);
        for (int x = 0; x < stride; ++x) out[y * stride + x] = int16_t(sample(r0, r1, b, x));
    }
}

template <class Src>
Dots dotsPortable(const cv::Mat& plane, const Bilinear& b, int window, int stride, const int16_t* Ix,
                  const int16_t* Iy) {
    Dots d;
    for (int y = 0; y < window; ++y) {
        const Src* r0 = windowRow<Src>(plane, b, y);
        const Src* r1 = windowRow<Src>(plane, b, y + 1);
        for (int x = 0; x < window; ++x) {
            const int64_t v = sample(r0, r1, b, x);
            d.x += v * Ix[y * stride + x];
            d.y += v * Iy[y * stride + x];
        }
    }
    return d;
}

// AVX2: sixteen samples a vector, as OpenCV's SSE2 path computes eight: the samples of both rows
// interleaved with their right neighbours, so that one madd applies a row's two weights.
[[gnu::target("avx2")]] inline __m256i load16(const uint8_t* p) {
    return _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}
[[gnu::target("avx2")]] inline __m256i load16(const int16_t* p) {
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
}

// (first, second) in every 32-bit lane, the order madd pairs them with interleaved samples.
[[gnu::target("avx2")]] inline __m256i weightPair(int first, int second) {
    return _mm256_set1_epi32(int(uint32_t(second) << 16 | uint32_t(first)));
}

template <class Src>
[[gnu::target("avx2")]] inline __m256i sample16(const Src* r0, const Src* r1, __m256i top, __m256i bottom) {
    const __m256i a = load16(r0), b = load16(r0 + 1), c = load16(r1), d = load16(r1 + 1);
    const __m256i half = _mm256_set1_epi32(1 << (kShift<Src> - 1));
    __m256i lo = _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpacklo_epi16(a, b), top),
                                  _mm256_madd_epi16(_mm256_unpacklo_epi16(c, d), bottom));
    __m256i hi = _mm256_add_epi32(_mm256_madd_epi16(_mm256_unpackhi_epi16(a, b), top),
                                  _mm256_madd_epi16(_mm256_unpackhi_epi16(c, d), bottom));
    lo = _mm256_srai_epi32(_mm256_add_epi32(lo, half), kShift<Src>);
    hi = _mm256_srai_epi32(_mm256_add_epi32(hi, half), kShift<Src>);
    return _mm256_packs_epi32(lo, hi);  // unpack and pack both work within 128-bit halves: back in order
}

[[gnu::target("avx2")]] void sampleWindowAvx2(const cv::Mat& plane, const Bilinear& b, int window, int stride,
                                              int16_t* out) {
    const __m256i top = weightPair(b.w00, b.w01), bottom = weightPair(b.w10, b.w11);
    for (int y = 0; y < window; ++y) {
        const int16_t* r0 = windowRow<int16_t>(plane, b, y);
        const int16_t* r1 = windowRow<int16_t>(plane, b, y + 1);
        for (int x = 0; x < stride; x += 16)
            _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + y * stride + x), sample16(r0 + x, r1 + x, top, bottom));
    }
}

[[gnu::target("avx2")]] inline int64_t sum64(__m256i v) {
    const __m128i s = _mm_add_epi64(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
    return _mm_cvtsi128_si64(s) + _mm_extract_epi64(s, 1);
}

// The eight int32 lanes of `s` added into the four int64 lanes of `sum`.
[[gnu::target("avx2")]] inline __m256i widenInto(__m256i sum, __m256i s) {
    return _mm256_add_epi64(sum, _mm256_add_epi64(_mm256_cvtepi32_epi64(_mm256_castsi256_si128(s)),
                                                  _mm256_cvtepi32_epi64(_mm256_extracti128_si256(s, 1))));
}

// A madd lane is at most 2 * 8160 * 4080 (an image sample is at most 255 * 32, Scharr's derivative
// 255 * 16): 32 of them fit an int32 lane, which is then widened into the int64 sums.
template <class Src>
[[gnu::target("avx2")]] Dots dotsAvx2(const cv::Mat& plane, const Bilinear& b, int window, int stride,
                                      const int16_t* Ix, const int16_t* Iy) {
    const __m256i top = weightPair(b.w00, b.w01), bottom = weightPair(b.w10, b.w11);
    __m256i sx = _mm256_setzero_si256(), sy = sx, px = sx, py = sx;
    int pending = 0;
    for (int y = 0; y < window; ++y) {
        const Src* r0 = windowRow<Src>(plane, b, y);
        const Src* r1 = windowRow<Src>(plane, b, y + 1);
        for (int x = 0; x < stride; x += 16) {
            const __m256i v = sample16(r0 + x, r1 + x, top, bottom);
            px = _mm256_add_epi32(px, _mm256_madd_epi16(v, load16(Ix + y * stride + x)));
            py = _mm256_add_epi32(py, _mm256_madd_epi16(v, load16(Iy + y * stride + x)));
            if (++pending == 32) {
                sx = widenInto(sx, px);
                sy = widenInto(sy, py);
                px = py = _mm256_setzero_si256();
                pending = 0;
            }
        }
    }
    sx = widenInto(sx, px);
    sy = widenInto(sy, py);
    return {sum64(sx), sum64(sy)};
}

// The window of an int16 plane (a derivative) at `b`, `stride` columns a row.
void sampleWindow(const cv::Mat& plane, const Bilinear& b, int window, int stride, int16_t* out) {
    hasAvx2() ? sampleWindowAvx2(plane, b, window, stride, out) : sampleWindowPortable(plane, b, window, stride, out);
}

// Sum over the window of (plane sampled at `b`) * Ix and * Iy, with Ix and Iy zero past the window's columns.
template <class Src>
Dots dots(const cv::Mat& plane, const Bilinear& b, int window, int stride, const int16_t* Ix, const int16_t* Iy) {
    return hasAvx2() ? dotsAvx2<Src>(plane, b, window, stride, Ix, Iy)
                     : dotsPortable<Src>(plane, b, window, stride, Ix, Iy);
}

// Scharr's derivatives (3 10 3 across, -1 0 1 along, unscaled) of the inside rows `rows` of a padded
// image whose reflected border stands in for BORDER_REFLECT_101, and the zero border left and right of
// them. Vectorises in 16-bit lanes.
[[gnu::target_clones("avx2", "default")]] void scharrRows(const cv::Mat& image, int border, int width,
                                                          const cv::Range& rows, cv::Mat& dx, cv::Mat& dy) {
    for (int y = rows.start; y < rows.end; ++y) {
        const uint8_t* __restrict up = image.ptr<uint8_t>(border + y - 1) + border;
        const uint8_t* __restrict mid = image.ptr<uint8_t>(border + y) + border;
        const uint8_t* __restrict down = image.ptr<uint8_t>(border + y + 1) + border;
        int16_t* __restrict gx = dx.ptr<int16_t>(border + y) + border;
        int16_t* __restrict gy = dy.ptr<int16_t>(border + y) + border;
        for (int x = 0; x < width; ++x) {
            gx[x] = int16_t(3 * (up[x + 1] + down[x + 1] - up[x - 1] - down[x - 1]) + 10 * (mid[x + 1] - mid[x - 1]));
            gy[x] = int16_t(3 * (down[x - 1] + down[x + 1] - up[x - 1] - up[x + 1]) + 10 * (down[x] - up[x]));
        }
        for (int16_t* g : {gx, gy}) {
            std::fill(g - border, g, int16_t(0));
            std::fill(g + width, g + width + border, int16_t(0));
        }
    }
}

// The level's derivatives from its padded image.
void fillDerivatives(int border, LkLevel& level) {
    const int rows = level.size.height;
    for (cv::Mat* d : {&level.dx, &level.dy}) {
        d->create(level.image.size(), CV_16S);
        d->rowRange(0, border).setTo(0);
        d->rowRange(border + rows, d->rows).setTo(0);
    }
    // One band of rows per worker thread.
    cv::parallel_for_(
        cv::Range(0, rows),
        [&](const cv::Range& band) { scharrRows(level.image, border, level.size.width, band, level.dx, level.dy); },
        cv::getNumThreads());
}

struct Tracker {
    const LkPyramid& prev;
    const LkPyramid& next;
    const std::vector<cv::Point2f>& from;
    std::vector<cv::Point2f>& to;
    std::vector<uint8_t>& status;
    const LkParams& p;
    int maxLevel;

    void operator()(const cv::Range& range) const;
};

void Tracker::operator()(const cv::Range& range) const {
    // The derivative windows are held `stride` wide; the columns past the window are zero, so they add
    // nothing to any sum and the vectors need no remainder.
    const int win = p.window, stride = patchStride(win), held = win * stride;
    const float half = float(win - 1) / 2.f;
    std::vector<int16_t> buffer(size_t(held) * 2);
    int16_t* Ix = buffer.data();
    int16_t* Iy = Ix + held;
    const float epsilonSq = float(p.epsilon * p.epsilon);
    const float minEig = float(p.minEigThreshold), area2 = float(2 * win * win);
    for (int i = range.start; i < range.end; ++i) {
        status[size_t(i)] = 1;
        cv::Point2f nextPt;
        for (int level = maxLevel; level >= 0; --level) {
            const LkLevel& L = prev.levels[size_t(level)];
            const LkLevel& J = next.levels[size_t(level)];
            const float scale = 1.f / float(1 << level);
            const cv::Point2f prevPt = from[size_t(i)] * scale - cv::Point2f(half, half);
            if (level == maxLevel) nextPt = p.useInitialFlow ? to[size_t(i)] * scale : from[size_t(i)] * scale;
            else nextPt *= 2.f;
            Bilinear at;
            if (!locate(prevPt, L.size, win, prev.border, at)) {
                if (level == 0) status[size_t(i)] = 0;
                continue;
            }
            sampleWindow(L.dx, at, win, stride, Ix);
            sampleWindow(L.dy, at, win, stride, Iy);
            for (int y = 0; y < win; ++y) {
                std::fill(Ix + y * stride + win, Ix + (y + 1) * stride, int16_t(0));
                std::fill(Iy + y * stride + win, Iy + (y + 1) * stride, int16_t(0));
            }
            // The tensor is the derivative windows' dots with themselves; the image window's dots are
            // the part of the mismatch that stays the same at every step.
            const Dots gx = dots<int16_t>(L.dx, at, win, stride, Ix, Iy);
            const Dots gy = dots<int16_t>(L.dy, at, win, stride, Ix, Iy);
            const Dots image = dots<uint8_t>(L.image, at, win, stride, Ix, Iy);
            const float a11 = float(gx.x) * kSumScale, a12 = float(gx.y) * kSumScale, a22 = float(gy.y) * kSumScale;
            const float det = a11 * a22 - a12 * a12;
            const float smaller = (a22 + a11 - std::sqrt((a11 - a22) * (a11 - a22) + 4.f * a12 * a12)) / area2;
            if (smaller < minEig || det < FLT_EPSILON) {
                if (level == 0) status[size_t(i)] = 0;
                continue;
            }
            const float inv = 1.f / det;
            cv::Point2f previousStep(0.f, 0.f);
            cv::Point2f corner = nextPt - cv::Point2f(half, half);
            for (int iteration = 0; iteration < p.maxIterations; ++iteration) {
                Bilinear j;
                if (!locate(corner, J.size, win, next.border, j)) {
                    if (level == 0) status[size_t(i)] = 0;
                    break;
                }
                // b = sum (J - I) grad I.
                const Dots moved = dots<uint8_t>(J.image, j, win, stride, Ix, Iy);
                const float b1 = float(moved.x - image.x) * kSumScale, b2 = float(moved.y - image.y) * kSumScale;
                const cv::Point2f step((a12 * b2 - a22 * b1) * inv, (a12 * b1 - a11 * b2) * inv);
                corner += step;
                nextPt = corner + cv::Point2f(half, half);
                if (step.dot(step) <= epsilonSq) break;
                // Stepping back and forth across the answer: it lies halfway.
                if (iteration > 0 && std::abs(step.x + previousStep.x) < 0.01f &&
                    std::abs(step.y + previousStep.y) < 0.01f) {
                    nextPt -= step * 0.5f;
                    break;
                }
                previousStep = step;
            }
        }
        to[size_t(i)] = nextPt;
    }
}

}  // namespace

void buildLkPyramid(const cv::Mat& grey8, int window, int maxLevel, LkPyramid& out) {
    if (grey8.empty() || grey8.type() != CV_8UC1) throw Error("buildLkPyramid: expected a non-empty 8-bit grey image");
    if (window < 3 || maxLevel < 0) throw Error("buildLkPyramid: window must be at least 3 and maxLevel not negative");
    // A window's rows are read patchStride wide, plus one column for the bilinear weights.
    const int border = out.border = patchStride(window) + 1;
    std::vector<cv::Size> sizes{grey8.size()};
    for (int level = 1; level <= maxLevel; ++level) {
        const cv::Size size((sizes.back().width + 1) / 2, (sizes.back().height + 1) / 2);
        if (size.width <= window || size.height <= window) break;
        sizes.push_back(size);
    }
    out.levels.resize(sizes.size());
    const int reflect = cv::BORDER_REFLECT_101 | cv::BORDER_ISOLATED;
    for (size_t level = 0; level < sizes.size(); ++level) {
        LkLevel& L = out.levels[level];
        L.size = sizes[level];
        const cv::Rect inside(border, border, L.size.width, L.size.height);
        if (level == 0) {
            cv::copyMakeBorder(grey8, L.image, border, border, border, border, reflect);
        } else {
            // Reduced from the 8-bit level below, as OpenCV reduces it; the border is then filled round it in place.
            L.image.create(L.size.height + 2 * border, L.size.width + 2 * border, CV_8U);
            cv::Mat reduced = L.image(inside);
            const LkLevel& below = out.levels[level - 1];
            cv::pyrDown(below.image(cv::Rect(border, border, below.size.width, below.size.height)), reduced, L.size);
            cv::copyMakeBorder(reduced, L.image, border, border, border, border, reflect);
        }
        fillDerivatives(border, L);
    }
}

void trackLucasKanade(const LkPyramid& prev, const LkPyramid& next, const std::vector<cv::Point2f>& from,
                      std::vector<cv::Point2f>& to, std::vector<uint8_t>& status, const LkParams& params) {
    if (params.window < 3 || params.maxLevel < 0 || params.maxIterations < 1)
        throw Error("trackLucasKanade: window must be at least 3, maxLevel not negative, maxIterations positive");
    const int border = patchStride(params.window) + 1;
    if (prev.levels.empty() || next.levels.empty() || prev.border < border || next.border < border)
        throw Error("trackLucasKanade: the pyramids are empty or were built for a smaller window");
    if (params.useInitialFlow && to.size() != from.size())
        throw Error("trackLucasKanade: an initial guess needs one position per point");
    to.resize(from.size());
    status.assign(from.size(), 0);
    const int maxLevel = std::min({params.maxLevel, int(prev.levels.size()) - 1, int(next.levels.size()) - 1});
    // The points are independent: shared out among OpenCV's worker threads, in chunks of 16.
    const Tracker tracker{prev, next, from, to, status, params, maxLevel};
    cv::parallel_for_(cv::Range(0, int(from.size())), tracker, double(from.size()) / 16.0);
}

}  // namespace impasto
