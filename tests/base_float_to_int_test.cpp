// The base room's float-to-integer helpers against the standard library's: the same integers, halves
// and the floats next to them included.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "base/float_to_int.hpp"

using namespace impasto;

TEST(FloatToInt, AsTheStandardLibraryRounds) {
    std::vector<float> values{0.f, -0.f, 0.5f, 1.5f, 2.5f, 254.5f, 255.f, 65535.5f, 1e-30f, 16383.75f * 4.f};
    for (float v : {0.5f, 1.5f, 127.5f, 254.5f, 3.f, 100.f}) {
        values.push_back(std::nextafter(v, 0.f));
        values.push_back(std::nextafter(v, 1e9f));
    }
    for (int i = 0; i <= 255 * 64; ++i) values.push_back(float(i) / 64.f);
    for (int i = 0; i <= 1000; ++i) values.push_back(std::clamp(float(i) / 1000.f, 0.f, 1.f) * 255.f);
    for (const float v : values) {
        EXPECT_EQ(roundToUint(v), uint32_t(std::lround(v))) << v;
        EXPECT_EQ(floorToInt(v), int(std::floor(v))) << v;
        EXPECT_EQ(ceilToInt(v), int(std::ceil(v))) << v;
        EXPECT_EQ(floorToInt(-v), int(std::floor(-v))) << v;
        EXPECT_EQ(ceilToInt(-v), int(std::ceil(-v))) << v;
    }
}
