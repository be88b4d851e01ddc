#include "paint/hidden_strokes.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>

#include <glm/geometric.hpp>

#include "base/error.hpp"
#include "strokes/parallel_tasks.hpp"

namespace impasto {
namespace {

constexpr float kSpare = 1.f / 32.f;
// How far a trimmed quad reaches past the pixel centres it must hold: more than a rasterizer's snapping
// of its corners (to 1/16 px at least, Vulkan's fewest subpixel bits) and the float rounding of the
// shader's corner positions.
constexpr float kTrimSpare = 1.f / 8.f;
constexpr float kInf = std::numeric_limits<float>::infinity();
// The rows a strip of the canvas holds at least (one task's), and those whose spans are found together,
// eight to a vector.
constexpr uint32_t kStripRows = 32;
constexpr int32_t kBlockRows = 16;
// Below this a line's direction component is taken as 0 (its bound is a row bound instead), so that
// no bound divides by less: the quotients stay under 2e4 px, where a float is within 2e-3 px, well
// inside kSpare.
constexpr float kFlat = 1e-3f;

using Line = HiddenStrokes::Line;

// The straight-stroke shaders' geometry (straight_stroke.vert, straight_stroke.frag): the line from a
// to b runs on by `extend` past both ends; an antialiased stroke's alpha is radius + 1/2 minus the
// distance to it, clamped to [0, 1]; a textured one covers the rectangle radius + extend past the ends
// and radius across, which lies within radius x sqrt 2 of the extended line.
//
// Along the line from a (unit direction u, length len), a point at dy = y - a.y is at along = u.x (x - a.x)
// + u.y dy and across = u.x dy - u.y (x - a.x); the band between the discs is 0 <= along <= len,
// |across| < r. Each condition bounds x between two lines in dy, or, where its x coefficient is below
// kFlat, bounds dy instead: widened (outer) or narrowed (inner) by what the x term can add over the
// capsule, so that the outer capsule only grows and the inner one only shrinks.
Line lineOf(const QuadInstance& q, uint32_t height, HiddenStrokes::Rows& rows) {
    const glm::vec2 a0{q.ends.x, q.ends.y}, b0{q.ends.z, q.ends.w};
    const float radius = q.arc.w, extend = q.arc.x;
    const float len0 = glm::length(b0 - a0);
    const glm::vec2 u = len0 > 1e-6f ? (b0 - a0) / len0 : glm::vec2(1.f, 0.f);
    const glm::vec2 a = a0 - u * extend;
    const float len = len0 + 2.f * extend;
    const glm::vec2 b = a + u * len;
    const bool antialiased = q.brush == kAntialiasedBrush;
    const float outer = (antialiased ? radius + 0.5f : radius * std::sqrt(2.f)) + kSpare;
    const float inner = radius - 0.5f - kSpare;
    Line l{a.x, a.y, b.x, b.y, 0.f, -kInf, kInf, 0.f, u.x, u.y, extend, {}, {}, false};
    l.opaque = antialiased && (q.colour >> 24) == 255u && inner > 0.f;
    const float reach = len + 2.f * outer + 2.f;  // |x - a.x| over the capsule, with a pixel to spare
    const auto radiusOf = [&](float r, float grow) {
        HiddenStrokes::Radius c{r * r, kInf, -kInf, kInf};
        const auto rows = [&](float k, float lo, float hi) {  // k dy in [lo, hi], |k| ~ 1
            const float from = lo / k, to = hi / k;
            c.dyLo = std::max(c.dyLo, std::min(from, to));
            c.dyHi = std::min(c.dyHi, std::max(from, to));
        };
        if (std::abs(u.x) < kFlat) rows(u.y, -grow * std::abs(u.x) * reach, len + grow * std::abs(u.x) * reach);
        if (std::abs(u.y) >= kFlat) c.half = r / std::abs(u.y);
        else rows(u.x, -r - grow * std::abs(u.y) * reach, r + grow * std::abs(u.y) * reach);
        return c;
    };
    if (std::abs(u.x) >= kFlat) {
        l.alongM = -u.y / u.x;
        l.alongLo = std::min(0.f, len / u.x);
        l.alongHi = std::max(0.f, len / u.x);
    }
    if (std::abs(u.y) >= kFlat) l.acrossM = u.x / u.y;
    l.outer = radiusOf(outer, 1.f);
    l.inner = radiusOf(l.opaque ? inner : 0.f, -1.f);
    // The rows whose centres y + 1/2 lie within outer of the line's, on the canvas.
    const bool finite = std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(b.x) && std::isfinite(b.y) &&
                        std::isfinite(outer);
    const float first = std::max(std::ceil(std::min(a.y, b.y) - outer - 0.5f), 0.f);
    const float last = std::min(std::floor(std::max(a.y, b.y) + outer - 0.5f), float(height) - 1.f);
    rows = finite && first <= last ? HiddenStrokes::Rows{int32_t(first), int32_t(last)} : HiddenStrokes::Rows{1, 0};
    return l;
}

// The columns [first, last] (clamped to the canvas; first > last: none) whose pixel centres lie in the
// capsule of radius `c`, for `rows` rows (at most kBlockRows) from `top` on, eight at a time.
[[gnu::target_clones("avx2", "default")]] void rowColumns(const Line& line, const HiddenStrokes::Radius& radius,
                                                           int32_t top, int32_t rows, int32_t width,
                                                           int32_t* __restrict first, int32_t* __restrict last) {
    // Selections, not branches, and every operand read before the loop, so that the loop vectorises.
    const Line l = line;
    const HiddenStrokes::Radius c = radius;
    const float right = float(width - 1), canvas = float(width);
    const int32_t lanes = (rows + 7) & ~7;
    for (int32_t k = 0; k < lanes; ++k) {
        const float y = float(top + k) + 0.5f;
        const float da = y - l.ay, db = y - l.by;
        const float ha = c.r2 - da * da, hb = c.r2 - db * db;
        const float sa = std::sqrt(ha > 0.f ? ha : 0.f), sb = std::sqrt(hb > 0.f ? hb : 0.f);
        // Every value is computed before it is chosen: an operation under a condition could trap, and
        // the compiler would keep the branch.
        const float loA = l.ax - sa, hiA = l.ax + sa, loB = l.bx - sb, hiB = l.bx + sb;
        float lo = ha > 0.f ? loA : kInf, hi = ha > 0.f ? hiA : -kInf;
        lo = (hb > 0.f) & (loB < lo) ? loB : lo;
        hi = (hb > 0.f) & (hiB > hi) ? hiB : hi;
        const float alongLo = l.alongM * da + l.alongLo, acrossLo = l.acrossM * da - c.half;
        const float alongHi = l.alongM * da + l.alongHi, acrossHi = l.acrossM * da + c.half;
        const float sLo = l.ax + (alongLo > acrossLo ? alongLo : acrossLo);
        const float sHi = l.ax + (alongHi < acrossHi ? alongHi : acrossHi);
        const bool strip = (da >= c.dyLo) & (da <= c.dyHi) & (sLo < sHi);
        lo = strip & (sLo < lo) ? sLo : lo;
        hi = strip & (sHi > hi) ? sHi : hi;
        // Pixel centres x + 1/2 in [lo, hi], within the canvas (an empty row: first = width, last = -1).
        float f = std::ceil(lo - 0.5f), e = std::floor(hi - 0.5f);
        f = f < 0.f ? 0.f : f;
        f = f > canvas ? canvas : f;
        e = e < -1.f ? -1.f : e;
        e = e > right ? right : e;
        first[k] = int32_t(f);
        last[k] = int32_t(e);
    }
}

// The first and the last clear bit among the columns [first, last] of a row of bits (-1: none).
int32_t firstClear(const uint64_t* row, int32_t first, int32_t last) {
    const int32_t w0 = first >> 6, w1 = last >> 6;
    for (int32_t w = w0; w <= w1; ++w) {
        uint64_t clear = ~row[w];
        if (w == w0) clear &= ~0ull << (first & 63);
        if (w == w1) clear &= ~0ull >> (63 - (last & 63));
        if (clear) return w * 64 + std::countr_zero(clear);
    }
    return -1;
}

int32_t lastClear(const uint64_t* row, int32_t first, int32_t last) {
    const int32_t w0 = first >> 6, w1 = last >> 6;
    for (int32_t w = w1; w >= w0; --w) {
        uint64_t clear = ~row[w];
        if (w == w0) clear &= ~0ull << (first & 63);
        if (w == w1) clear &= ~0ull >> (63 - (last & 63));
        if (clear) return w * 64 + 63 - std::countl_zero(clear);
    }
    return -1;
}

// Sets the columns [first, last] of a row of bits.
void setAll(uint64_t* row, int32_t first, int32_t last) {
    const int32_t w0 = first >> 6, w1 = last >> 6;
    const uint64_t head = ~0ull << (first & 63), tail = ~0ull >> (63 - (last & 63));
    if (w0 == w1) {
        row[w0] |= head & tail;
        return;
    }
    row[w0] |= head;
    row[w1] |= tail;
    for (int32_t w = w0 + 1; w < w1; ++w) row[w] = ~0ull;
}

}  // namespace

HiddenStrokes::HiddenStrokes(uint32_t width, uint32_t height)
    : width_(width), height_(height), words_((width + 63) / 64) {}

size_t HiddenStrokes::drop(const QuadBatch& all, QuadBatch& visible) {
    if (all.kind != QuadKind::StraightStroke || all.layerStart.size() > 2)
        throw Error("internal error: hidden strokes are found among one layer of straight strokes");
    const size_t n = all.quads.size();
    if (all.wide && all.wideColours.size() != n)
        throw Error("internal error: " + std::to_string(all.wideColours.size()) + " wide colours for " +
                    std::to_string(n) + " quads");
    lines_.resize(n);
    rows_.resize(n);
    constexpr size_t kChunk = 4096;
    forEachTask((n + kChunk - 1) / kChunk, workerCount(n, kChunk), [&](size_t c) {
        for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
            lines_[i] = lineOf(all.quads[i], height_, rows_[i]);
        }
    });
    opaque_.assign(size_t(height_) * words_, 0);
    // A strip of rows' pixels see only the strokes that reach them, so each strip decides on its own,
    // last stroke first: a stroke shows in it where it reaches a pixel no later opaque paint covers, and
    // then its own opaque middle covers its pixels there. (Where it is hidden in a strip, its middle
    // there is covered already.) A stroke shows if it shows in any strip, over the ranges its pixels
    // there span. Each strip reads the strokes in one pass, from their rows alone where they miss it.
    // One strip a thread: a strip reads the lines of the strokes that reach it, scattered through the
    // drawing order, and the more strips, the sparser (and the less the prefetcher helps) each one's
    // reads of memory that at the paper's density outgrows the caches; the strokes across a strip's
    // edges are read twice, too.
    const size_t threads = workerCount(height_, kStripRows);
    const size_t strips = threads;
    shown_.resize(strips);
    forEachTask(strips, threads, [&](size_t strip) {
        const int32_t top = int32_t(height_ * strip / strips), bottom = int32_t(height_ * (strip + 1) / strips) - 1;
        // Filled apart and stored once (forEachTask).
        std::vector<Shown> shown = std::move(shown_[strip]);
        shown.clear();
        alignas(32) int32_t first[kBlockRows], last[kBlockRows];
        for (size_t i = n; i-- > 0;) {
            if (rows_[i].last < top || rows_[i].first > bottom) continue;
            const Line& l = lines_[i];
            const int32_t from = std::max(rows_[i].first, top), to = std::min(rows_[i].last, bottom);
            // Along and across the line are linear along a row, so a row's first and last clear
            // columns in the stroke's span bound its pixels there that show: which of the two bounds
            // which range follows from the line's direction.
            const bool alongGrows = l.ux >= 0.f, acrossGrows = l.uy <= 0.f;
            QuadTrim seen{kInf, -kInf, kInf, -kInf};
            for (int32_t y0 = from; y0 <= to; y0 += kBlockRows) {
                const int32_t rows = std::min(to - y0 + 1, kBlockRows);
                rowColumns(l, l.outer, y0, rows, int32_t(width_), first, last);
                for (int32_t k = 0; k < rows; ++k) {
                    if (first[k] > last[k]) continue;
                    const uint64_t* row = &opaque_[size_t(y0 + k) * words_];
                    int32_t lo, hi;
                    if (const int32_t w = first[k] >> 6; w == last[k] >> 6) {  // most spans lie in one word
                        const uint64_t clear = ~row[w] & (~0ull << (first[k] & 63)) & (~0ull >> (63 - (last[k] & 63)));
                        if (!clear) continue;
                        lo = w * 64 + std::countr_zero(clear);
                        hi = w * 64 + 63 - std::countl_zero(clear);
                    } else {
                        lo = firstClear(row, first[k], last[k]);
                        if (lo < 0) continue;
                        hi = lastClear(row, lo, last[k]);
                    }
                    const float dy = float(y0 + k) + 0.5f - l.ay;
                    const float dLo = float(lo) + 0.5f - l.ax, dHi = float(hi) + 0.5f - l.ax;
                    const float alongY = l.uy * dy - l.extend, acrossY = l.ux * dy;
                    seen.alongLo = std::min(seen.alongLo, l.ux * (alongGrows ? dLo : dHi) + alongY);
                    seen.alongHi = std::max(seen.alongHi, l.ux * (alongGrows ? dHi : dLo) + alongY);
                    seen.acrossLo = std::min(seen.acrossLo, acrossY - l.uy * (acrossGrows ? dLo : dHi));
                    seen.acrossHi = std::max(seen.acrossHi, acrossY - l.uy * (acrossGrows ? dHi : dLo));
                }
            }
            if (!(seen.alongLo <= seen.alongHi)) continue;
            shown.push_back({uint32_t(i), seen});
            if (!l.opaque) continue;
            for (int32_t y0 = from; y0 <= to; y0 += kBlockRows) {
                const int32_t rows = std::min(to - y0 + 1, kBlockRows);
                rowColumns(l, l.inner, y0, rows, int32_t(width_), first, last);
                for (int32_t k = 0; k < rows; ++k)
                    if (first[k] <= last[k]) setAll(&opaque_[size_t(y0 + k) * words_], first[k], last[k]);
            }
        }
        shown_[strip] = std::move(shown);
    });
    keep_.assign(n, 0);
    seen_.resize(n);
    for (const std::vector<Shown>& shown : shown_)
        for (const auto& [i, seen] : shown) {
            QuadTrim& t = seen_[i];
            if (!keep_[i]) {
                keep_[i] = 1;
                t = seen;
                continue;
            }
            t = {std::min(t.alongLo, seen.alongLo), std::max(t.alongHi, seen.alongHi),
                 std::min(t.acrossLo, seen.acrossLo), std::max(t.acrossHi, seen.acrossHi)};
        }

    visible.kind = all.kind;
    visible.wide = all.wide;
    visible.quads.clear();
    visible.wideColours.clear();
    if (visible.quads.capacity() < n) visible.quads.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        if (!keep_[i]) continue;
        visible.quads.push_back(all.quads[i]);
        const QuadTrim& t = seen_[i];
        setTrim(visible.quads.back(), {t.alongLo - kTrimSpare, t.alongHi + kTrimSpare, t.acrossLo - kTrimSpare,
                                       t.acrossHi + kTrimSpare});
        if (all.wide) visible.wideColours.push_back(all.wideColours[i]);
    }
    visible.layerStart = {0, uint32_t(visible.quads.size())};
    visible.strokesPerLayer = all.strokesPerLayer;
    return n - visible.quads.size();
}

}  // namespace impasto
