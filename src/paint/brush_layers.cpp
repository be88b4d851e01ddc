#include "paint/brush_layers.hpp"

#include <algorithm>
#include <cmath>

#include "base/error.hpp"

namespace impasto {
namespace {

// One channel of every brush, as a plane of w x h per brush.
struct Planes {
    int w = 0, h = 0, count = 0;
    std::vector<int> v;
    int at(int layer, int x, int y) const {
        return v[(size_t(layer) * size_t(h) + size_t(std::clamp(y, 0, h - 1))) * size_t(w) + size_t(std::clamp(x, 0, w - 1))];
    }
};

// 2x2 box filter: the next mip level. Without the filtered levels the fine bristle grooves alias into
// hard stripes on narrow strokes, and the bump normal flickers.
Planes halved(const Planes& p) {
    Planes out{p.w / 2, p.h / 2, p.count, {}};
    out.v.resize(size_t(out.count) * size_t(out.w) * size_t(out.h));
    for (int l = 0; l < p.count; ++l)
        for (int y = 0; y < out.h; ++y)
            for (int x = 0; x < out.w; ++x) {
                const int sum = p.at(l, 2 * x, 2 * y) + p.at(l, 2 * x + 1, 2 * y) + p.at(l, 2 * x, 2 * y + 1) +
                                p.at(l, 2 * x + 1, 2 * y + 1);
                out.v[(size_t(l) * size_t(out.h) + size_t(y)) * size_t(out.w) + size_t(x)] = (sum + 2) / 4;
            }
    return out;
}

// The bilinear tap of a level's plane at the centre of full-resolution texel (x, y), clamped at the
// edges as the sampler clamps: what a fetch at that level would read there.
float tapAt(const Planes& level, int layer, int x, int y, int fullW, int fullH) {
    const float fx = (float(x) + 0.5f) * float(level.w) / float(fullW) - 0.5f;
    const float fy = (float(y) + 0.5f) * float(level.h) / float(fullH) - 0.5f;
    const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    const float ax = fx - float(x0), ay = fy - float(y0);
    const auto row = [&](int yy) {
        return (1.f - ax) * float(level.at(layer, x0, yy)) + ax * float(level.at(layer, x0 + 1, yy));
    };
    return (1.f - ay) * row(y0) + ay * row(y0 + 1);
}

int encodeSlope(int difference) {
    return int(std::clamp(std::lround(127.5f + kReliefSlopeScale * float(difference)), 0L, 255L));
}

}  // namespace

std::vector<uint8_t> bakeBrushLayers(const BrushAtlas& atlas) {
    if (atlas.width != kBrushAtlasWidth || atlas.height != kBrushAtlasHeight || atlas.count < 1 ||
        atlas.texels.size() != size_t(atlas.count) * size_t(atlas.width) * size_t(atlas.height) * 2)
        throw Error("brush atlas: expected " + std::to_string(kBrushAtlasWidth) + "x" +
                    std::to_string(kBrushAtlasHeight) + " brushes of two channels");
    const int w = atlas.width, h = atlas.height;
    Planes heights{w, h, atlas.count, std::vector<int>(size_t(atlas.count) * size_t(w) * size_t(h))};
    for (size_t i = 0; i < heights.v.size(); ++i) heights.v[i] = atlas.texels[2 * i + 1];

    std::vector<uint8_t> out(size_t(atlas.count) * kReliefLevels * size_t(w) * size_t(h) * 4);
    Planes level = heights;
    for (int l = 0; l < kReliefLevels; ++l) {
        // The differences one texel apart at this level (the sampler's clamp at the edges), encoded
        // as a fetch of that level would have read them, then resampled.
        Planes along{level.w, level.h, level.count, std::vector<int>(level.v.size())};
        Planes across = along;
        for (int b = 0; b < level.count; ++b)
            for (int y = 0; y < level.h; ++y)
                for (int x = 0; x < level.w; ++x) {
                    const size_t i = (size_t(b) * size_t(level.h) + size_t(y)) * size_t(level.w) + size_t(x);
                    along.v[i] = encodeSlope(level.at(b, x - 1, y) - level.at(b, x + 1, y));
                    across.v[i] = encodeSlope(level.at(b, x, y - 1) - level.at(b, x, y + 1));
                }
        for (int b = 0; b < atlas.count; ++b)
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x) {
                    const size_t src = atlas.offset(b, x, y);
                    uint8_t* t = &out[((size_t(b * kReliefLevels + l) * size_t(h) + size_t(y)) * size_t(w) + size_t(x)) * 4];
                    t[0] = atlas.texels[src];
                    t[1] = atlas.texels[src + 1];
                    // At level 0 the tap is the texel itself.
                    t[2] = uint8_t(std::lround(tapAt(along, b, x, y, w, h)));
                    t[3] = uint8_t(std::lround(tapAt(across, b, x, y, w, h)));
                }
        if (l + 1 < kReliefLevels) level = halved(level);
    }
    if (!atlas.colours.empty()) {
        if (atlas.colours.size() != size_t(atlas.count) * size_t(w) * size_t(h) * 4)
            throw Error("brush atlas: expected a colour texture for every brush");
        out.insert(out.end(), atlas.colours.begin(), atlas.colours.end());
    }
    return out;
}

}  // namespace impasto
