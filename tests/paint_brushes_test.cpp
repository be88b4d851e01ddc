// The brush atlas contract the stroke renderer relies on (see brushes.hpp), and that the styles really are
// different brushes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <unistd.h>

#include "base/error.hpp"
#include "io/image_io.hpp"
#include "paint/brush_layers.hpp"
#include "paint/brushes.hpp"

using namespace impasto;

namespace {

float uOf(const BrushAtlas& a, int x) { return (float(x) + 0.5f) / float(a.width); }
float vOf(const BrushAtlas& a, int y) { return (float(y) + 0.5f) / float(a.height); }

// The mean absolute height step between neighbouring opaque-core texels, along u (dx = 1) or across v.
double meanHeightStep(const BrushAtlas& a, int b, int dx, int dy) {
    double sum = 0;
    int n = 0;
    for (int y = 12; y < a.height - 12 - dy; ++y)
        for (int x = a.width / 4 + 4; x < 3 * a.width / 4 - 4 - dx; ++x) {
            sum += std::abs(int(a.heightAt(b, x + dx, y + dy)) - int(a.heightAt(b, x, y)));
            ++n;
        }
    return sum / n;
}

}  // namespace

TEST(Brushes, AtlasHasTheAdvertisedLayout) {
    const BrushAtlas a = makeBrushAtlas(5);
    EXPECT_EQ(a.width, 256);
    EXPECT_EQ(a.height, 64);
    EXPECT_EQ(a.count, 5);
    EXPECT_EQ(a.texels.size(), size_t(5 * 256 * 64 * 2));
    EXPECT_THROW(makeBrushAtlas(0), Error);
}

TEST(Brushes, CoreIsFullyOpaqueOnTheBodyAndNearTheCapJoins) {
    const BrushAtlas a = makeBrushAtlas(8);
    // Texels a bilinear fetch inside |v - 0.5| < 0.35 may blend: one texel beyond the boundary.
    const float margin = 1.f / float(a.height);
    for (int b = 0; b < a.count; ++b)
        for (int y = 0; y < a.height; ++y) {
            if (std::abs(vOf(a, y) - 0.5f) >= 0.35f + margin) continue;
            for (int x = 0; x < a.width; ++x) {
                const float u = uOf(a, x);
                if (u < 0.24f || u > 0.76f) continue;
                ASSERT_EQ(a.alphaAt(b, x, y), 255) << "brush " << b << " x " << x << " y " << y;
            }
        }
}

TEST(Brushes, SidesAndCapsTaperToZero) {
    const BrushAtlas a = makeBrushAtlas(8);
    for (int b = 0; b < a.count; ++b) {
        for (int y = 0; y < a.height; ++y) {
            EXPECT_LE(a.alphaAt(b, 0, y), 3) << "start tip, brush " << b;
            EXPECT_LE(a.alphaAt(b, a.width - 1, y), 3) << "end tip, brush " << b;
        }
        int partial = 0;
        for (int x = 0; x < a.width; ++x) {
            EXPECT_LE(a.alphaAt(b, x, 0), 3) << "side, brush " << b;
            EXPECT_LE(a.alphaAt(b, x, a.height - 1), 3) << "side, brush " << b;
            for (int y = 0; y < a.height; ++y) partial += a.alphaAt(b, x, y) > 20 && a.alphaAt(b, x, y) < 235;
        }
        // A smooth fall-off, not a hard cut: a good number of texels in between.
        EXPECT_GT(partial, 500) << "brush " << b;
        // The cap gets narrower towards the tip: at u = 0.1 the opaque span is shorter than on the body.
        int bodySpan = 0, capSpan = 0;
        for (int y = 0; y < a.height; ++y) {
            bodySpan += a.alphaAt(b, a.width / 2, y) == 255;
            capSpan += a.alphaAt(b, int(0.1f * a.width), y) == 255;
        }
        EXPECT_LT(capSpan, bodySpan) << "brush " << b;
    }
}

TEST(Brushes, HeightHasGroovesAlongTheStroke) {
    const BrushAtlas a = makeBrushAtlas(4);
    for (int b = 0; b < 3; ++b) {  // the bristle styles; the knife is smooth on purpose
        const double across = meanHeightStep(a, b, 0, 1), along = meanHeightStep(a, b, 1, 0);
        EXPECT_GT(across, 1.5 * along) << brushStyleName(brushStyleOf(b));
        EXPECT_GT(across, 2.0) << brushStyleName(brushStyleOf(b));
    }
}

TEST(Brushes, StylesDifferAndSeedsAreDeterministic) {
    const BrushAtlas a = makeBrushAtlas(4, 7);
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) {
            double diff = 0;
            for (int y = 0; y < a.height; ++y)
                for (int x = 0; x < a.width; ++x)
                    diff += std::abs(int(a.heightAt(i, x, y)) - int(a.heightAt(j, x, y)));
            EXPECT_GT(diff / (a.width * a.height), 8.0) << i << " vs " << j;
        }
    EXPECT_EQ(makeBrushAtlas(4, 7).texels, a.texels);
    EXPECT_NE(makeBrushAtlas(4, 8).texels, a.texels);
    // Brush 4 has brush 0's style but its own details.
    const BrushAtlas eight = makeBrushAtlas(8, 7);
    EXPECT_EQ(brushStyleOf(4), brushStyleOf(0));
    EXPECT_FALSE(std::equal(eight.texels.begin(), eight.texels.begin() + 256 * 64 * 2,
                            eight.texels.begin() + 4 * 256 * 64 * 2));
}

TEST(Brushes, DebugPngShowsAlphaAndHeightSideBySide) {
    const auto p = std::filesystem::temp_directory_path() / ("impasto-brushes-" + std::to_string(::getpid()) + ".png");
    const BrushAtlas a = makeBrushAtlas(4);
    writeImageAtomic(p.string(), brushAtlasSheet(a));
    const cv::Mat sheet = readImageRgb8(p.string());
    std::filesystem::remove(p);
    EXPECT_GT(sheet.cols, 2 * a.width);
    EXPECT_GT(sheet.rows, 4 * a.height);
}

// The layers the shaders read (brush_layers.hpp): every layer keeps its brush's mask and height at
// full resolution, and its relief is the height map's differences at the layer's level.
namespace {

int layerTexel(const std::vector<uint8_t>& layers, int layer, int x, int y, int channel) {
    return layers[((size_t(layer) * kBrushAtlasHeight + size_t(y)) * kBrushAtlasWidth + size_t(x)) * 4 + size_t(channel)];
}

}  // namespace

TEST(BrushLayers, EveryLayerKeepsTheMaskAndLevelZeroHoldsTheNeighbourDifferences) {
    const BrushAtlas a = makeBrushAtlas(3);
    const std::vector<uint8_t> layers = bakeBrushLayers(a);
    ASSERT_EQ(layers.size(), size_t(3 * kReliefLevels) * kBrushAtlasWidth * kBrushAtlasHeight * 4);
    const auto h = [&](int b, int x, int y) {
        return int(a.heightAt(b, std::clamp(x, 0, a.width - 1), std::clamp(y, 0, a.height - 1)));
    };
    for (int b = 0; b < 3; ++b)
        for (int y = 0; y < a.height; ++y)
            for (int x = 0; x < a.width; ++x) {
                for (int level = 0; level < kReliefLevels; ++level) {
                    ASSERT_EQ(layerTexel(layers, b * kReliefLevels + level, x, y, 0), a.alphaAt(b, x, y));
                    ASSERT_EQ(layerTexel(layers, b * kReliefLevels + level, x, y, 1), a.heightAt(b, x, y));
                }
                const auto encoded = [](int d) { return int(std::lround(127.5f + kReliefSlopeScale * float(d))); };
                ASSERT_EQ(layerTexel(layers, b * kReliefLevels, x, y, 2), std::clamp(encoded(h(b, x - 1, y) - h(b, x + 1, y)), 0, 255));
                ASSERT_EQ(layerTexel(layers, b * kReliefLevels, x, y, 3), std::clamp(encoded(h(b, x, y - 1) - h(b, x, y + 1)), 0, 255));
            }
}

TEST(BrushLayers, CoarserLevelsAreTheirLevelResampledBilinearly) {
    const BrushAtlas a = makeBrushAtlas(4);
    const std::vector<uint8_t> layers = bakeBrushLayers(a);
    // Between two texel centres of level L a bilinear resampling is linear: across the stroke, three
    // full-resolution texels in one such interval have a second difference of rounding only. Level 0's
    // grooves have large ones, so the test sees a layer that kept its fine relief.
    const auto largestSecondDifference = [&](int layer, int level, bool withinIntervals) {
        const int spacing = 1 << level, levelHeight = kBrushAtlasHeight >> level;
        const auto interval = [&](int y) { return int(std::floor((float(y) + 0.5f) / float(spacing) - 0.5f)); };
        int largest = 0;
        for (int x = 0; x < kBrushAtlasWidth; ++x)
            for (int y = 1; y + 1 < kBrushAtlasHeight; ++y) {
                const int i = interval(y);
                if (withinIntervals && (i < 0 || i + 1 >= levelHeight || interval(y - 1) != i || interval(y + 1) != i))
                    continue;
                largest = std::max(largest, std::abs(layerTexel(layers, layer, x, y - 1, 3) - 2 * layerTexel(layers, layer, x, y, 3) +
                                                     layerTexel(layers, layer, x, y + 1, 3)));
            }
        return largest;
    };
    for (int b = 0; b < 4; ++b) {
        EXPECT_GT(largestSecondDifference(b * kReliefLevels, 0, false), 10) << "brush " << b;
        for (int level = 1; level + 1 < kReliefLevels; ++level)
            EXPECT_LE(largestSecondDifference(b * kReliefLevels + level, level, true), 2) << "brush " << b << " level " << level;
        // The last level is one texel across: no difference across the stroke is left.
        const int top = b * kReliefLevels + kReliefLevels - 1;
        for (int y = 0; y < a.height; ++y)
            for (int x = 0; x < a.width; ++x) ASSERT_EQ(layerTexel(layers, top, x, y, 3), 128) << x << "," << y;
    }
}

TEST(BrushLayers, RefusesAnAtlasOfAnotherSize) {
    BrushAtlas a = makeBrushAtlas(1);
    a.texels.pop_back();
    EXPECT_THROW(bakeBrushLayers(a), Error);
}
