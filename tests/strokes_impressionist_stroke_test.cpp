// Litwinowicz 1997 §3.A: the initial grid, the stored random perturbations, the stroke colour.
#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "base/error.hpp"
#include "base/params.hpp"
#include "strokes/impressionist_colour.hpp"
#include "strokes/impressionist_stroke.hpp"

using namespace impasto;

TEST(ImpressionistStroke, GridAt640x480StartsWith76800Strokes) {
    const ImpressionistParams p;
    const auto strokes = initialStrokes(640, 480, p, 7);
    ASSERT_EQ(strokes.size(), 76800u);  // §4: 640/2 * 480/2
    std::set<uint32_t> ids;
    std::set<std::pair<float, float>> centres;
    for (const auto& s : strokes) {
        ids.insert(s.id);
        centres.insert({s.centre.x, s.centre.y});
        // Centres at 1, 3, 5 ... (spacing/2 + i * spacing).
        EXPECT_EQ(std::fmod(s.centre.x, 2.f), 1.f);
        EXPECT_EQ(std::fmod(s.centre.y, 2.f), 1.f);
    }
    EXPECT_EQ(ids.size(), 76800u);
    EXPECT_EQ(centres.size(), 76800u);
    // Random drawing order: consecutive strokes are rarely grid neighbours.
    int neighbours = 0;
    for (size_t i = 1; i < strokes.size(); ++i)
        if (std::abs(strokes[i].centre.x - strokes[i - 1].centre.x) <= 2.f &&
            std::abs(strokes[i].centre.y - strokes[i - 1].centre.y) <= 2.f)
            ++neighbours;
    EXPECT_LT(neighbours, 20);
}

TEST(ImpressionistStroke, PerturbationsStayInThePapersRanges) {
    const ImpressionistParams p;
    const auto strokes = initialStrokes(320, 240, p, 3);
    float lo[7] = {1e9f, 1e9f, 1e9f, 1e9f, 1e9f, 1e9f, 1e9f}, hi[7] = {-1e9f, -1e9f, -1e9f, -1e9f, -1e9f, -1e9f, -1e9f};
    for (const auto& s : strokes) {
        const float v[7] = {s.length, s.radius, s.dColour.r, s.dColour.g, s.dColour.b, s.dIntensity, s.dAngle};
        for (int k = 0; k < 7; ++k) lo[k] = std::min(lo[k], v[k]), hi[k] = std::max(hi[k], v[k]);
    }
    const float rad15 = float(15.0 * M_PI / 180.0);
    const float want[7][2] = {{4.f, 10.f}, {1.5f, 2.f}, {-15.f, 15.f}, {-15.f, 15.f}, {-15.f, 15.f}, {0.85f, 1.15f},
                              {-rad15, rad15}};
    for (int k = 0; k < 7; ++k) {
        EXPECT_GE(lo[k], want[k][0]) << k;
        EXPECT_LE(hi[k], want[k][1]) << k;
        // With 19,200 draws the whole range is used.
        EXPECT_LT(lo[k] - want[k][0], 0.01f * (want[k][1] - want[k][0])) << k;
        EXPECT_GT(hi[k] - want[k][1], -0.01f * (want[k][1] - want[k][0])) << k;
    }
}

TEST(ImpressionistStroke, PerturbationsAreFixedBySeedAndId) {
    const ImpressionistParams p;
    const ImpressionistStroke a = makeStroke(42, {10.f, 20.f}, p, 5);
    const ImpressionistStroke b = makeStroke(42, {300.f, 1.f}, p, 5);  // elsewhere, later: the same look
    EXPECT_EQ(a.length, b.length);
    EXPECT_EQ(a.radius, b.radius);
    EXPECT_EQ(a.dColour, b.dColour);
    EXPECT_EQ(a.dIntensity, b.dIntensity);
    EXPECT_EQ(a.dAngle, b.dAngle);
    const ImpressionistStroke c = makeStroke(43, {10.f, 20.f}, p, 5);
    const ImpressionistStroke d = makeStroke(42, {10.f, 20.f}, p, 6);
    EXPECT_NE(a.length, c.length);
    EXPECT_NE(a.length, d.length);

    const auto s1 = initialStrokes(100, 60, p, 9), s2 = initialStrokes(100, 60, p, 9);
    ASSERT_EQ(s1.size(), s2.size());
    for (size_t i = 0; i < s1.size(); ++i) {
        EXPECT_EQ(s1[i].id, s2[i].id);
        EXPECT_EQ(s1[i].length, s2[i].length);
    }
}

TEST(ImpressionistStroke, ColourIsTheBilinearSamplePerturbedAndClamped) {
    cv::Mat rgb(4, 4, CV_8UC3, cv::Scalar(100, 200, 250));
    rgb.at<cv::Vec3b>(0, 1) = cv::Vec3b(200, 200, 250);  // pixel (1, 0): its centre is (1.5, 0.5)
    const cv::Mat src = impressionistColourSource(rgb);
    ImpressionistStroke s;
    s.centre = {1.0f, 0.5f};  // halfway between pixel (0,0) and pixel (1,0)
    s.dColour = {10.f, -20.f, 15.f};
    s.dIntensity = 1.1f;
    const glm::vec3 c = strokeColour(s, src);
    EXPECT_NEAR(c.r, (150.f + 10.f) * 1.1f / 255.f, 1e-5f);
    EXPECT_NEAR(c.g, (200.f - 20.f) * 1.1f / 255.f, 1e-5f);
    EXPECT_NEAR(c.b, 1.f, 1e-6f);  // (250 + 15) * 1.1 clamps to 255
}

TEST(ImpressionistStroke, RunningColourBlendsSmallChangesAndTakesLargeOnes) {
    ImpressionistStroke s;
    s.centre = {2.f, 2.f};
    std::vector<ImpressionistStroke> strokes{s};
    const Following following{24.f, 0.25f};
    const auto paintWith = [&](double grey) {
        colourStrokes(strokes, impressionistColourSource(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(grey))), following);
        return strokes[0].colour.r * 255.f;
    };
    EXPECT_NEAR(paintWith(100), 100.f, 1e-3f);  // the first sample is taken as it is
    EXPECT_NEAR(paintWith(108), 102.f, 1e-3f);  // within 24: a quarter of the way
    EXPECT_NEAR(paintWith(200), 200.f, 1e-3f);  // the content changed: at once
    // follow = 0 is the paper: every frame's sample as it is.
    colourStrokes(strokes, impressionistColourSource(cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(190))));
    EXPECT_NEAR(strokes[0].colour.r * 255.f, 190.f, 1e-3f);
}

TEST(ImpressionistStroke, EightBitFrameGivesTheColoursOfItsFloatSource) {
    // Noise, so that every stroke's four pixels differ; strokes anywhere, off the frame included.
    cv::Mat rgb8(37, 53, CV_8UC3);
    cv::RNG rng(11);
    rng.fill(rgb8, cv::RNG::UNIFORM, 0, 256);
    std::vector<ImpressionistStroke> strokes(500);
    for (ImpressionistStroke& s : strokes) {
        s.centre = {rng.uniform(-2.f, 55.f), rng.uniform(-2.f, 39.f)};
        s.dColour = {rng.uniform(-15.f, 15.f), rng.uniform(-15.f, 15.f), rng.uniform(-15.f, 15.f)};
        s.dIntensity = rng.uniform(0.85f, 1.15f);
    }
    std::vector<ImpressionistStroke> fromBytes = strokes, fromFloats = strokes;
    colourStrokes(fromBytes, rgb8);
    colourStrokes(fromFloats, impressionistColourSource(rgb8));
    size_t grey = 0;
    for (size_t i = 0; i < strokes.size(); ++i) {
        EXPECT_EQ(fromBytes[i].colour, fromFloats[i].colour) << "stroke " << i;
        EXPECT_EQ(fromBytes[i].sampledColour, fromFloats[i].sampledColour) << "stroke " << i;
        grey += fromBytes[i].colour.x == fromBytes[i].colour.y;
    }
    EXPECT_LT(grey, strokes.size() / 10) << "the channels are read in their order";
    EXPECT_THROW(colourStrokes(fromBytes, cv::Mat(4, 4, CV_8UC4, cv::Scalar::all(1))), Error);
}
