// `impasto eval --explain`'s bookkeeping: the shapes a curly dump writes read back as written, each pixel
// charged to the right stroke change, and the causes' parts adding up to the frame's error.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>
#include <unistd.h>

#include "base/error.hpp"
#include "eval/error_causes.hpp"
#include "eval/stroke_stats.hpp"
#include "io/stroke_dump.hpp"

namespace fs = std::filesystem;
using namespace impasto;

namespace {

const cv::Size kSize{64, 48};

StrokeShape shape(uint32_t id, StrokeChange change, std::vector<glm::vec2> points, float opacity = 1.f,
                  glm::vec3 colour = {0.5f, 0.5f, 0.5f}) {
    StrokeShape s;
    s.id = id;
    s.change = change;
    s.opacity = opacity;
    s.widthPx = 4.f;
    s.colour = colour;
    s.points = std::move(points);
    return s;
}

ErrorCause at(const cv::Mat& labels, int x, int y) { return ErrorCause(labels.at<uint8_t>(y, x)); }

cv::Mat noMotion() { return cv::Mat::zeros(kSize, CV_32FC2); }

}  // namespace

TEST(ErrorCauses, ShapesReadBackAsTheDumpWroteThem) {
    const fs::path dir = fs::temp_directory_path() / ("impasto-shapes-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    Stroke s;
    s.id = 7;
    s.layer = 2;
    s.controlPoints = {{1.5f, 2.25f}, {10.f, 4.f}, {20.f, 9.5f}};
    s.colour = {0.25f, 0.5f, 0.75f};
    s.widthPx = 6.f;
    s.opacity = 0.5f;
    s.change = StrokeChange::Shortened;
    writeStrokeDump(dir.string(), 3, {s});
    const auto shapes = readStrokeShapes(strokeShapesPath(dir.string(), 3));
    fs::remove_all(dir);
    ASSERT_EQ(shapes.size(), 1u);
    EXPECT_EQ(shapes[0].id, 7u);
    EXPECT_EQ(shapes[0].layer, 2);
    EXPECT_EQ(shapes[0].change, StrokeChange::Shortened);
    EXPECT_FLOAT_EQ(shapes[0].opacity, 0.5f);
    EXPECT_FLOAT_EQ(shapes[0].widthPx, 6.f);
    EXPECT_NEAR(shapes[0].colour.b, 0.75f, 1e-4f);
    ASSERT_EQ(shapes[0].points.size(), 3u);
    EXPECT_NEAR(shapes[0].points[0].y, 2.25f, 0.01f);
    EXPECT_NEAR(shapes[0].points[2].x, 20.f, 0.01f);
}

TEST(ErrorCauses, MalformedShapesNameTheFileAndLine) {
    const fs::path file = fs::temp_directory_path() / ("impasto-shapes-bad-" + std::to_string(::getpid()) + ".csv");
    std::ofstream(file) << "id,layer,change,opacity,width,r,g,b,points\n1,0,kept,1,4,0,0,0,3 4;5 6\n2,0,wobbled,1,4,0,0,0,1 1\n";
    try {
        readStrokeShapes(file.string());
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("line 3: 'wobbled' is not a stroke change"), std::string::npos) << e.what();
    }
    fs::remove(file);
}

TEST(ErrorCauses, TheTopmostStrokeOfTheFrameOwnsThePixel) {
    const std::vector<StrokeShape> before{shape(1, StrokeChange::Kept, {{5, 10}, {30, 10}})};
    const std::vector<StrokeShape> now{shape(1, StrokeChange::Kept, {{5, 10}, {30, 10}}),
                                       shape(2, StrokeChange::Born, {{20, 10}, {40, 10}}, 1.f / 6.f)};
    const cv::Mat labels = errorCauseLabels(kSize, before, now, noMotion());
    EXPECT_EQ(at(labels, 10, 10), ErrorCause::Kept);
    EXPECT_EQ(at(labels, 25, 10), ErrorCause::FadingIn);  // drawn over stroke 1 there
    EXPECT_EQ(at(labels, 38, 10), ErrorCause::FadingIn);
    EXPECT_EQ(at(labels, 10, 40), ErrorCause::NoStroke);
}

TEST(ErrorCauses, AVanishedStrokeIsChargedWhereItWasCarriedByTheFlow) {
    const std::vector<StrokeShape> before{shape(1, StrokeChange::Kept, {{5, 30}, {50, 30}}),
                                          shape(2, StrokeChange::Kept, {{10, 10}, {20, 10}})};
    const std::vector<StrokeShape> now{shape(1, StrokeChange::Kept, {{5, 30}, {50, 30}})};
    cv::Mat flow(kSize, CV_32FC2, cv::Scalar(0.f, 6.f));  // the scene moved 6 px down
    const cv::Mat labels = errorCauseLabels(kSize, before, now, flow);
    EXPECT_EQ(at(labels, 15, 16), ErrorCause::Vanished);
    EXPECT_EQ(at(labels, 15, 9), ErrorCause::NoStroke);  // not where it was in the frame before
    EXPECT_EQ(at(labels, 30, 30), ErrorCause::Kept);
}

TEST(ErrorCauses, ChangesAreToldApart) {
    const std::vector<StrokeShape> before{
        shape(1, StrokeChange::Kept, {{5, 5}, {20, 5}}), shape(2, StrokeChange::Kept, {{5, 15}, {20, 15}}),
        shape(3, StrokeChange::Kept, {{5, 25}, {20, 25}}), shape(4, StrokeChange::Kept, {{5, 35}, {20, 35}}, 0.5f),
        shape(5, StrokeChange::Kept, {{40, 5}, {60, 5}}), shape(8, StrokeChange::Kept, {{25, 46}, {60, 46}})};
    const std::vector<StrokeShape> now{
        shape(1, StrokeChange::Reshaped, {{5, 5}, {20, 5}}), shape(2, StrokeChange::Extended, {{5, 15}, {28, 15}}),
        shape(3, StrokeChange::Kept, {{5, 25}, {20, 25}}, 1.f, {0.6f, 0.5f, 0.5f}),
        shape(4, StrokeChange::Kept, {{5, 35}, {20, 35}}, 0.75f), shape(5, StrokeChange::Retiring, {{40, 5}, {60, 5}}, 0.5f),
        shape(6, StrokeChange::GapFill, {{45, 30}}), shape(7, StrokeChange::Born, {{45, 40}, {55, 40}}),
        shape(8, StrokeChange::Shortened, {{25, 46}, {40, 46}})};
    const cv::Mat labels = errorCauseLabels(kSize, before, now, noMotion());
    EXPECT_EQ(at(labels, 12, 5), ErrorCause::Reshaped);
    EXPECT_EQ(at(labels, 25, 15), ErrorCause::Extended);
    EXPECT_EQ(at(labels, 12, 25), ErrorCause::Recoloured);
    EXPECT_EQ(at(labels, 12, 35), ErrorCause::FadingIn);  // still ramping up its opacity
    EXPECT_EQ(at(labels, 50, 5), ErrorCause::FadingOut);
    EXPECT_EQ(at(labels, 45, 30), ErrorCause::GapFill);
    EXPECT_EQ(at(labels, 50, 40), ErrorCause::BornOpaque);
    EXPECT_EQ(at(labels, 30, 46), ErrorCause::Shortened);
    EXPECT_EQ(at(labels, 55, 46), ErrorCause::Shortened);  // where its cut-off end was
}

TEST(ErrorCauses, ThePartsAddUpToTheFramesError) {
    const std::vector<StrokeShape> before{shape(1, StrokeChange::Kept, {{5, 10}, {30, 10}}),
                                          shape(2, StrokeChange::Kept, {{5, 30}, {30, 30}})};
    const std::vector<StrokeShape> now{shape(1, StrokeChange::Kept, {{5, 10}, {30, 10}})};
    const cv::Mat labels = errorCauseLabels(kSize, before, now, noMotion());
    cv::Mat error(kSize, CV_32F, cv::Scalar(0.001f));
    error(cv::Rect(5, 28, 26, 5)) = 0.5f;  // where stroke 2 vanished
    cv::Mat mask(kSize, CV_8U, cv::Scalar(255));
    mask(cv::Rect(0, 44, 64, 4)) = 0;  // occluded rows do not count
    ErrorCauseMeter meter;
    meter.add(error, mask, labels);
    const ErrorCauses r = meter.result();
    ASSERT_EQ(r.frames, 1);
    const double kept = double(cv::countNonZero(mask));
    double sum = 0, pixels = 0;
    for (size_t c = 0; c < kErrorCauseCount; ++c) sum += r.error[c], pixels += r.pixelShare[c];
    cv::Mat counted;
    mask.convertTo(counted, CV_32F, 1.0 / 255.0);
    EXPECT_NEAR(sum, cv::sum(error.mul(counted))[0] / kept, 1e-6);
    EXPECT_NEAR(pixels, 1.0, 1e-9);
    EXPECT_GT(r.error[size_t(ErrorCause::Vanished)], 0.95 * sum);
    EXPECT_GT(r.worstFivePercentShare, 0.9);

    const cv::Mat painting(kSize, CV_8UC3, cv::Scalar(200, 100, 50));
    const cv::Mat view = drawTemporalError(painting, error, labels);
    ASSERT_EQ(view.size(), kSize);
    const cv::Vec3b red = errorCauseColour(ErrorCause::Vanished);
    EXPECT_GT(view.at<cv::Vec3b>(30, 15)[0], 0.8 * red[0]);    // the error shows in its cause's colour
    EXPECT_LT(view.at<cv::Vec3b>(40, 50)[0], 0.3 * 200 + 10);  // quiet paint is darkened
}
