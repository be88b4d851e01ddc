#include "paint/brushes.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core.hpp>

#include "base/error.hpp"

namespace impasto {

namespace {

constexpr float kPi = 3.14159265358979f;

// Everything inside this normalised distance from the skeleton is fully opaque. 0.7 is the contract
// (|v - 0.5| < 0.35); the margin of a little over one texel keeps bilinear fetches at 0.7 at 255 too.
constexpr float kCoreRadius = 0.75f;

uint64_t splitmix64(uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

// A reproducible random number in [0, 1) for a lattice point: the noise below is built only from these.
class LatticeHash {
public:
    explicit LatticeHash(uint64_t seed) : seed_(splitmix64(seed)) {}

    float at(int64_t i, int64_t j = 0) const {
        const uint64_t h = splitmix64(seed_ ^ splitmix64(uint64_t(i) * 0x632BE59BD9B4E019ull + uint64_t(j)));
        return float(h >> 40) / float(1ull << 24);
    }

    // Smooth value noise in [0, 1): lattice values blended with a smoothstep, so no visible grid.
    float noise(float x, float y = 0.f) const {
        const float fx = std::floor(x), fy = std::floor(y);
        const auto ix = int64_t(fx), iy = int64_t(fy);
        const float tx = smooth(x - fx), ty = smooth(y - fy);
        const float top = lerp(at(ix, iy), at(ix + 1, iy), tx);
        const float bottom = lerp(at(ix, iy + 1), at(ix + 1, iy + 1), tx);
        return lerp(top, bottom, ty);
    }

private:
    static float smooth(float t) { return t * t * (3.f - 2.f * t); }
    static float lerp(float a, float b, float t) { return a + (b - a) * t; }
    uint64_t seed_;
};

float smoothstep(float e0, float e1, float x) {
    const float t = std::clamp((x - e0) / (e1 - e0), 0.f, 1.f);
    return t * t * (3.f - 2.f * t);
}

// What makes one style look unlike another; every amount is relative (heights are normalised at the end).
struct StyleRecipe {
    int bristles;        // grooves across the width
    float grooveDepth;   // bristle grooves running along u
    float dome;          // paint thicker along the middle (round brushes) or thinner (scraped knife)
    float edgeRidge;     // paint pushed up along the outline
    float grain;         // fine noise
    float skips;         // dry brush: stretches where a bristle carried little paint
    float scrapes;       // palette knife: a few sharp lines dragged along
    float sideRagged;    // how much the sides fray (alpha)
    float tipRagged;     // how unequal the bristle ends are at the caps (alpha)
    float capExponent;   // 2 = round cap, larger = squarer cap of a flat brush
};

StyleRecipe recipeFor(BrushStyle style) {
    switch (style) {
        case BrushStyle::FlatBristle: return {18, 0.45f, 0.08f, 0.16f, 0.07f, 0.0f, 0.0f, 0.45f, 0.6f, 4.0f};
        case BrushStyle::RoundSoft: return {11, 0.18f, 0.45f, 0.10f, 0.05f, 0.0f, 0.0f, 0.20f, 0.15f, 2.0f};
        case BrushStyle::DryStreaky: return {28, 0.55f, 0.04f, 0.12f, 0.12f, 0.4f, 0.0f, 0.90f, 1.0f, 3.0f};
        case BrushStyle::PaletteKnife: return {1, 0.0f, -0.12f, 0.65f, 0.03f, 0.0f, 0.35f, 0.10f, 0.2f, 2.6f};
    }
    return recipeFor(BrushStyle::FlatBristle);
}

// One texel's position in brush space. a runs across the width (-1 and 1 are the sides); s is how far into
// a cap the texel lies (0 at the join with the body, 1 at the tip; negative on the body).
struct BrushPoint {
    float u, a, s;
};

BrushPoint brushPoint(int x, int y, int width, int height) {
    const float u = (float(x) + 0.5f) / float(width);
    const float v = (float(y) + 0.5f) / float(height);
    const float a = (v - 0.5f) * 2.f;
    float s = -1.f;
    if (u < 0.25f) s = (0.25f - u) / 0.25f;
    if (u > 0.75f) s = (u - 0.75f) / 0.25f;
    return {u, a, s};
}

// Normalised distance from the skeleton: |a| on the body, a superellipse around the cap's centre.
float outlineDistance(const BrushPoint& p, float exponent) {
    if (p.s <= 0.f) return std::abs(p.a);
    return std::pow(std::pow(p.s, exponent) + std::pow(std::abs(p.a), exponent), 1.f / exponent);
}

float alphaOf(const BrushPoint& p, const StyleRecipe& r, const LatticeHash& hash) {
    const float dist = outlineDistance(p, r.capExponent);
    if (dist <= kCoreRadius) return 1.f;  // exact, not merely close: the coverage contract
    // The outline frays: along u on the sides, per bristle at the tips. Edges stay within [0.86, 0.97].
    const float side = hash.noise(p.u * 40.f, p.a > 0.f ? 11.f : 23.f);
    const float bristleEnd = hash.noise((p.a + 1.f) * 0.5f * float(std::max(r.bristles, 6)) * 1.7f, 37.f);
    // Bristle ends fade in over the first part of the cap, so the outline has no step at the join.
    const float tip = r.tipRagged * bristleEnd * smoothstep(0.f, 0.4f, p.s);
    const float fray = std::max(r.sideRagged * side, tip);
    const float edge = 0.97f - 0.11f * std::clamp(fray, 0.f, 1.f);
    float alpha = 1.f - smoothstep(kCoreRadius, edge, dist);
    // Separate bristle hairs show as thin gaps only in the soft fringe.
    const float hair = hash.noise((p.a + 1.f) * 40.f, p.u * 3.f + 51.f);
    alpha *= 1.f - r.sideRagged * 0.5f * smoothstep(0.5f, 0.9f, hair) * smoothstep(kCoreRadius, 1.f, dist);
    return std::clamp(alpha, 0.f, 1.f);
}

float heightOf(const BrushPoint& p, const StyleRecipe& r, const LatticeHash& hash, float skew) {
    const float dist = outlineDistance(p, r.capExponent);
    // Bristles wander slowly across the width as the stroke goes on.
    const float a = p.a + 0.05f * (hash.noise(p.u * 3.f, 71.f) - 0.5f);
    float h = 0.f;
    if (r.grooveDepth > 0.f) {
        const float q = (a + 1.f) * 0.5f * float(r.bristles);
        const float k = std::floor(q);
        const float depth = 0.5f + 0.5f * hash.at(int64_t(k), 101);
        const float along = 0.6f + 0.4f * hash.noise(p.u * 5.f + k * 13.1f, 103.f);
        h += r.grooveDepth * depth * along * (0.5f - 0.5f * std::cos(2.f * kPi * (q - k)));
        if (r.skips > 0.f) {
            // A starved bristle leaves a low, flat trail for a while, then picks up paint again.
            const float starved = smoothstep(0.6f, 0.8f, hash.noise(p.u * 9.f, k * 7.3f + 131.f));
            h -= r.skips * starved * depth;
        }
    }
    h += r.dome * (1.f - std::min(dist * dist, 1.f));
    h += skew * a;  // a knife lays paint thicker on one side
    const float ridge = (dist - 0.84f) / 0.07f;
    h += r.edgeRidge * std::exp(-ridge * ridge);
    if (r.scrapes > 0.f) {
        for (int i = 0; i < 4; ++i) {
            const float at = -0.6f + 1.2f * hash.at(i, 151);
            const float d = (a - at) / 0.025f;
            h -= r.scrapes * (0.4f + 0.6f * hash.at(i, 157)) * std::exp(-d * d);
        }
    }
    h += r.grain * (hash.noise(p.u * 128.f, (a + 1.f) * 32.f) - 0.5f);
    return h;
}

// One plane of w x h bytes (stride channels apart, from offset) resampled to dw x dh floats in [0, 255]:
// a box filter along an axis the brush is larger on, so fine bristles average rather than alias, and
// bilinear along one it is smaller on.
std::vector<float> resampled(const std::vector<uint8_t>& src, int w, int h, int stride, int offset, int dw, int dh) {
    const auto axis = [](int from, int to) {
        // Per output index, the source indices and weights that make it.
        std::vector<std::vector<std::pair<int, float>>> taps;
        taps.resize(size_t(to));
        for (int o = 0; o < to; ++o) {
            if (from > to) {
                const double a = double(o) * from / to, b = double(o + 1) * from / to;
                for (int i = int(std::floor(a)); i < int(std::ceil(b)); ++i) {
                    const double cover = std::min(b, double(i + 1)) - std::max(a, double(i));
                    if (cover > 0) taps[size_t(o)].push_back({std::min(i, from - 1), float(cover / (b - a))});
                }
            } else {
                const double x = std::clamp((o + 0.5) * from / to - 0.5, 0.0, double(from - 1));
                const int i = int(std::floor(x));
                const float t = float(x - i);
                taps[size_t(o)].push_back({i, 1.f - t});
                if (t > 0.f) taps[size_t(o)].push_back({std::min(i + 1, from - 1), t});
            }
        }
        return taps;
    };
    const auto across = axis(w, dw), down = axis(h, dh);
    std::vector<float> rows(size_t(dw) * size_t(h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < dw; ++x) {
            float v = 0.f;
            for (const auto& [i, wt] : across[size_t(x)]) v += wt * float(src[(size_t(y) * size_t(w) + size_t(i)) * size_t(stride) + size_t(offset)]);
            rows[size_t(y) * size_t(dw) + size_t(x)] = v;
        }
    std::vector<float> out(size_t(dw) * size_t(dh));
    for (int y = 0; y < dh; ++y)
        for (int x = 0; x < dw; ++x) {
            float v = 0.f;
            for (const auto& [i, wt] : down[size_t(y)]) v += wt * rows[size_t(i) * size_t(dw) + size_t(x)];
            out[size_t(y) * size_t(dw) + size_t(x)] = v;
        }
    return out;
}

uint8_t toByte(float v) { return uint8_t(std::clamp(std::lround(v), 0L, 255L)); }

}  // namespace

BrushStyle brushStyleOf(int brushIndex) { return BrushStyle(((brushIndex % 4) + 4) % 4); }

const char* brushStyleName(BrushStyle style) {
    switch (style) {
        case BrushStyle::FlatBristle: return "flat bristle";
        case BrushStyle::RoundSoft: return "round soft";
        case BrushStyle::DryStreaky: return "dry streaky";
        case BrushStyle::PaletteKnife: return "palette knife";
    }
    return "?";
}

BrushAtlas makeBrushAtlas(int count, uint64_t seed) {
    if (count < 1 || count > 256) throw Error("brush atlas: count must be in [1, 256], got " + std::to_string(count));
    BrushAtlas atlas;
    atlas.width = kBrushAtlasWidth;
    atlas.height = kBrushAtlasHeight;
    atlas.count = count;
    atlas.texels.assign(size_t(count) * atlas.width * atlas.height * 2, 0);

    std::vector<float> alpha(size_t(atlas.width) * atlas.height), height(alpha.size());
    for (int b = 0; b < count; ++b) {
        const StyleRecipe recipe = recipeFor(brushStyleOf(b));
        const LatticeHash hash(seed * 0x100000001B3ull + uint64_t(b));
        const float skew = recipe.scrapes > 0.f ? 0.15f * (hash.at(0, 7) - 0.5f) : 0.f;
        float lo = std::numeric_limits<float>::max(), hi = std::numeric_limits<float>::lowest();
        for (int y = 0; y < atlas.height; ++y) {
            for (int x = 0; x < atlas.width; ++x) {
                const BrushPoint p = brushPoint(x, y, atlas.width, atlas.height);
                const size_t i = size_t(y) * atlas.width + x;
                alpha[i] = alphaOf(p, recipe, hash);
                height[i] = heightOf(p, recipe, hash, skew);
                if (alpha[i] > 0.f) {
                    lo = std::min(lo, height[i]);
                    hi = std::max(hi, height[i]);
                }
            }
        }
        // Stretch each brush's relief over most of the byte range, so bumpStrength means the same for all.
        const float scale = hi > lo ? 1.f / (hi - lo) : 0.f;
        for (int y = 0; y < atlas.height; ++y) {
            for (int x = 0; x < atlas.width; ++x) {
                const size_t i = size_t(y) * atlas.width + x;
                const float h = std::clamp((height[i] - lo) * scale, 0.f, 1.f);
                const size_t o = atlas.offset(b, x, y);
                atlas.texels[o] = uint8_t(std::lround(alpha[i] * 255.f));
                atlas.texels[o + 1] = uint8_t(std::lround(16.f + h * 224.f));
            }
        }
    }
    return atlas;
}

BrushAtlas makeBrushAtlas(int count, const std::vector<UserBrush>& user, uint64_t seed) {
    BrushAtlas atlas = makeBrushAtlas(count, seed);
    if (user.empty()) return atlas;
    if (count + int(user.size()) > 256)
        throw Error("brush atlas: at most 256 brushes, got " + std::to_string(count + user.size()));
    const int w = atlas.width, h = atlas.height;
    const size_t plane = size_t(w) * size_t(h);
    const bool colours = std::any_of(user.begin(), user.end(), [](const UserBrush& b) { return !b.rgba.empty(); });
    if (colours) {
        atlas.colours.assign(size_t(count + int(user.size())) * plane * 4, 255);
        for (int b = 0; b < count; ++b)
            for (size_t i = 0; i < plane; ++i) atlas.colours[(size_t(b) * plane + i) * 4 + 3] = atlas.texels[(size_t(b) * plane + i) * 2];
    }
    for (const UserBrush& brush : user) {
        const size_t n = size_t(brush.width) * size_t(brush.height);
        const bool rgba = !brush.rgba.empty();
        if (brush.width < 1 || brush.height < 1 || (rgba ? brush.rgba.size() != 4 * n : brush.alpha.size() != n || brush.relief.size() != n))
            throw Error("brush '" + brush.name + "': its pixels do not match its size");
        std::vector<float> alpha, relief;
        if (rgba) {
            std::vector<uint8_t> luminance(n);
            for (size_t i = 0; i < n; ++i)
                luminance[i] = toByte(0.299f * brush.rgba[4 * i] + 0.587f * brush.rgba[4 * i + 1] + 0.114f * brush.rgba[4 * i + 2]);
            alpha = resampled(brush.rgba, brush.width, brush.height, 4, 3, w, h);
            relief = resampled(luminance, brush.width, brush.height, 1, 0, w, h);
            const size_t b = size_t(atlas.count);
            for (int c = 0; c < 3; ++c) {
                const std::vector<float> channel = resampled(brush.rgba, brush.width, brush.height, 4, c, w, h);
                for (size_t i = 0; i < plane; ++i) atlas.colours[(b * plane + i) * 4 + size_t(c)] = toByte(channel[i]);
            }
            for (size_t i = 0; i < plane; ++i) atlas.colours[(b * plane + i) * 4 + 3] = toByte(alpha[i]);
        } else {
            alpha = resampled(brush.alpha, brush.width, brush.height, 1, 0, w, h);
            relief = resampled(brush.relief, brush.width, brush.height, 1, 0, w, h);
            if (colours)
                for (size_t i = 0; i < plane; ++i) atlas.colours[(size_t(atlas.count) * plane + i) * 4 + 3] = toByte(alpha[i]);
        }
        for (size_t i = 0; i < plane; ++i) {
            atlas.texels.push_back(toByte(alpha[i]));
            atlas.texels.push_back(toByte(relief[i]));
        }
        ++atlas.count;
    }
    return atlas;
}

cv::Mat brushAtlasSheet(const BrushAtlas& atlas) {
    constexpr int gap = 4;
    cv::Mat sheet(atlas.count * (atlas.height + gap) + gap, 2 * atlas.width + 3 * gap, CV_8UC1, cv::Scalar(128));
    for (int b = 0; b < atlas.count; ++b) {
        const int top = gap + b * (atlas.height + gap);
        for (int y = 0; y < atlas.height; ++y) {
            auto* row = sheet.ptr<uint8_t>(top + y);
            for (int x = 0; x < atlas.width; ++x) {
                row[gap + x] = atlas.alphaAt(b, x, y);
                row[2 * gap + atlas.width + x] = atlas.heightAt(b, x, y);
            }
        }
    }
    return sheet;
}

}  // namespace impasto
