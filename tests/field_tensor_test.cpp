// The tensor field compute passes (Chen 2011 §3.1) against the plain CPU reference, on real
// photos and on synthetic images whose answer is known.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "base/error.hpp"
#include "field/gpu_tensor_field.hpp"
#include "frame/frame_input.hpp"
#include "gpu/barriers.hpp"
#include "gpu/commands.hpp"
#include "gpu/timestamps.hpp"
#include "support/field_run.hpp"
#include "support/gpu_test.hpp"
#include "support/tensor_field_reference.hpp"

#include <opencv2/imgproc.hpp>

namespace impasto {
namespace {

using testing::GpuTest;

const std::vector<int> kCells = {20, 12, 6};

struct GpuField {
    TensorPyramid pyramid;
    std::vector<DetailMap> detail;
};

GpuField runGpu(gpu::Context& ctx, const cv::Mat& rgb, const FieldParams& params,
                const std::vector<int>& cells = kCells) {
    FrameInput input(ctx, uint32_t(rgb.cols), uint32_t(rgb.rows), 1);
    GpuTensorField field(ctx, input.buffer(), uint32_t(rgb.cols), uint32_t(rgb.rows), params,
                         std::vector<uint32_t>(cells.begin(), cells.end()));
    gpu::GpuTimer timer(ctx, 16);
    testing::runField(ctx, input, field, rgb, timer);
    return {field.pyramid(), field.detailMaps()};
}

// Angle between the stroke directions of two tensors, in degrees (directions are axial: 0..90).
double directionError(glm::vec2 a, glm::vec2 b) {
    double d = std::abs(glm::dot(strokeDirectionOf(a), strokeDirectionOf(b)));
    return std::acos(std::min(1.0, d)) * 180.0 / M_PI;
}

class FieldOnPhoto : public GpuTest, public ::testing::WithParamInterface<const char*> {};

// Tolerance: float maths on the GPU (atan, cos, sin, exp) differ from the CPU's in the last bits,
// so a pixel sitting exactly at the magnitude threshold may land on the other side and nudge its
// region. We ask that 99.5% of the regions of every level agree within 1e-3 and that 99.5% of
// the finest stroke directions agree within 1 degree; detail magnitudes within 1e-4.
// Asserts the GPU field of rgb against the CPU reference, within the tolerance above.
void expectMatchesReference(gpu::Context& ctx, const cv::Mat& rgb, const std::vector<int>& cells,
                            const FieldParams& params = {}) {
    GpuField gpuField = runGpu(ctx, rgb, params, cells);
    auto ref = reference::computeTensorField(rgb, params, cells);

    ASSERT_EQ(gpuField.pyramid.levels.size(), ref.pyramid.levels.size());
    for (size_t k = 0; k < ref.pyramid.levels.size(); ++k) {
        const TensorLevel& g = gpuField.pyramid.levels[k];
        const TensorLevel& c = ref.pyramid.levels[k];
        ASSERT_EQ(g.width, c.width);
        ASSERT_EQ(g.height, c.height);
        size_t close = 0, sameDirection = 0;
        for (size_t i = 0; i < c.tensor.size(); ++i) {
            if (glm::length(g.tensor[i] - c.tensor[i]) <= 1e-3f) ++close;
            if (directionError(g.tensor[i], c.tensor[i]) <= 1.0) ++sameDirection;
            EXPECT_NE(g.source[i], TensorSource::None) << "hole at level " << k << " region " << i;
        }
        EXPECT_GE(double(close), 0.995 * double(c.tensor.size())) << "level " << k;
        EXPECT_GE(double(sameDirection), 0.995 * double(c.tensor.size())) << "level " << k;
    }
    ASSERT_EQ(gpuField.detail.size(), ref.detail.size());
    for (size_t l = 0; l < ref.detail.size(); ++l) {
        ASSERT_EQ(gpuField.detail[l].meanMagnitude.size(), ref.detail[l].meanMagnitude.size());
        for (size_t i = 0; i < ref.detail[l].meanMagnitude.size(); ++i)
            EXPECT_NEAR(gpuField.detail[l].meanMagnitude[i], ref.detail[l].meanMagnitude[i], 1e-4) << "layer " << l;
    }
}

TEST_P(FieldOnPhoto, GpuMatchesTheCpuReference) { expectMatchesReference(ctx(), testing::loadPhoto(GetParam()), kCells); }

// Region sums come from 2 x 2 block sums when every region side is even, and from the pixels
// otherwise; odd frame sides leave half-empty blocks along the right and bottom, whose partial
// regions must still sum exactly their own pixels.
TEST_F(GpuTest, OddSidesAndOddCellsMatchTheCpuReference) {
    const cv::Mat photo = testing::loadPhoto("fruits.jpg");
    const cv::Mat odd = photo(cv::Rect(0, 0, photo.cols - 1, photo.rows - 3)).clone();
    ASSERT_EQ(odd.cols % 2, 1);
    ASSERT_EQ(odd.rows % 2, 1);
    expectMatchesReference(ctx(), odd, kCells);              // blocks, partial ones at two sides
    expectMatchesReference(ctx(), odd, {20, 13, 6});         // an odd layer: the pixels themselves
}

// The Sobel pass makes four columns at a time and sums the default 4 x 4 base regions itself; every
// other base side is summed by region_sum, from the blocks (even) or the pixels (odd). Each width
// leaves a different number of columns in the last run of four, and of pixels in the last region.
TEST_F(GpuTest, EveryBaseRegionSideAndRunRemainderMatchesTheCpuReference) {
    const cv::Mat photo = testing::loadPhoto("fruits.jpg");
    for (int trim : {1, 2, 3}) {
        SCOPED_TRACE("width " + std::to_string(photo.cols - trim));
        expectMatchesReference(ctx(), photo(cv::Rect(0, 0, photo.cols - trim, photo.rows - trim)).clone(), kCells);
    }
    for (int side : {6, 5}) {
        SCOPED_TRACE("base regions of " + std::to_string(side) + " px");
        FieldParams params;
        params.regionPx = side;
        expectMatchesReference(ctx(), photo, kCells, params);
    }
}

// The pyramid's small top levels are filled, pulled and pushed by one workgroup (pyramid_top.comp);
// in a small frame that is every level, the base included.
TEST_F(GpuTest, SmallFramesMatchTheCpuReferenceFromTheBaseUp) {
    cv::Mat small;
    cv::resize(testing::loadPhoto("fruits.jpg"), small, cv::Size(60, 44), 0.0, 0.0, cv::INTER_AREA);
    expectMatchesReference(ctx(), small, {12, 8, 6});
}

INSTANTIATE_TEST_SUITE_P(RealPhotos, FieldOnPhoto, ::testing::Values("fruits.jpg", "baboon.jpg", "building.jpg"));

// The timed passes must account for the submission. lavapipe takes a timestamp when llvmpipe next
// flushes the scene it was binned into; once anything has been drawn (as a painter has, from its
// first frame on) a compute pass's begin stamp was taken after the pass ran, and the tensor field's
// passes read ~7 ms of a 60-90 ms submission at 1024x768 — unless the timer flushes at each stamp.
TEST_F(GpuTest, TimedPassesAccountForTheWholeSubmission) {
    if (ctx().properties().deviceType != VK_PHYSICAL_DEVICE_TYPE_CPU)
        GTEST_SKIP() << "a GPU has submission costs outside the passes; the check is for CPU drivers";
    cv::Mat rgb = testing::loadPhoto("fruits.jpg");
    cv::resize(rgb, rgb, cv::Size(1024, 768), 0, 0, cv::INTER_AREA);
    FrameInput input(ctx(), uint32_t(rgb.cols), uint32_t(rgb.rows), 1);
    GpuTensorField field(ctx(), input.buffer(), uint32_t(rgb.cols), uint32_t(rgb.rows), FieldParams{},
                         std::vector<uint32_t>(kCells.begin(), kCells.end()));
    gpu::Image canvas(ctx(), 64, 64, 1, VK_FORMAT_R8G8B8A8_UNORM, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT, "canvas");
    input.upload(rgb);
    gpu::CommandRecorder rec(ctx());
    gpu::GpuTimer timer(ctx(), 16);
    for (int run = 0; run < 2; ++run) {  // the first run also pays for first-use costs
        VkCommandBuffer cmd = rec.begin();
        timer.reset(cmd);
        // A cleared canvas first, as a painter's previous frame leaves llvmpipe binning.
        gpu::pipelineBarrier(ctx(), cmd, {},
                             {gpu::imageBarrier(canvas.handle(), VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                                VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT, VK_IMAGE_LAYOUT_UNDEFINED,
                                                VK_PIPELINE_STAGE_2_COLOR_ATTACHMENT_OUTPUT_BIT,
                                                VK_ACCESS_2_COLOR_ATTACHMENT_WRITE_BIT,
                                                VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL)});
        VkRenderingAttachmentInfo attachment{VK_STRUCTURE_TYPE_RENDERING_ATTACHMENT_INFO};
        attachment.imageView = canvas.view();
        attachment.imageLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
        attachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
        attachment.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
        VkRenderingInfo rendering{VK_STRUCTURE_TYPE_RENDERING_INFO};
        rendering.renderArea = {{0, 0}, {64, 64}};
        rendering.layerCount = 1;
        rendering.colorAttachmentCount = 1;
        rendering.pColorAttachments = &attachment;
        ctx().fn().cmdBeginRendering(cmd, &rendering);
        ctx().fn().cmdEndRendering(cmd);
        input.recordUpload(cmd, timer);
        field.record(cmd, timer);
        const auto start = std::chrono::steady_clock::now();
        rec.submitAndWait("timestamp accounting test");
        const double wallMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
        if (run == 0) continue;
        double timedMs = 0;
        for (const auto& [name, ms] : timer.results()) {
            timedMs += ms;
            if (name == "sobel_tensor" || name == "region_sum") {
                EXPECT_GT(ms, 0.02 * wallMs) << name;
            }
        }
        EXPECT_GE(timedMs, 0.6 * wallMs) << "timed " << timedMs << " ms of a " << wallMs << " ms submission";
        EXPECT_LE(timedMs, 1.01 * wallMs + 0.5);
    }
}

// The per-pixel magnitude the CPU reads back (the impressionist style's edges), with the luminance
// blurred before the gradient or not: against luminance, a Gaussian of the same radius (3 sigma,
// clamped border) and the Sobel on the CPU. With the pyramid or alone; alone, no pyramid pass runs.
TEST_F(GpuTest, MagnitudeMatchesTheCpuWithAndWithoutBlurAndPyramid) {
    cv::Mat rgb = testing::loadPhoto("fruits.jpg", {203, 151});  // odd: partial workgroups and borders
    for (FieldOutputs outputs : {FieldOutputs::PyramidAndMagnitude, FieldOutputs::Magnitude})
        for (float sigma : {0.f, 1.5f, 5.5f}) {
            const bool alone = outputs == FieldOutputs::Magnitude;
            SCOPED_TRACE(std::string(alone ? "alone" : "with the pyramid") + ", sigma " + std::to_string(sigma));
            FieldParams params;
            params.blurSigma = sigma;
            FrameInput input(ctx(), uint32_t(rgb.cols), uint32_t(rgb.rows), 1);
            GpuTensorField field(ctx(), input.buffer(), uint32_t(rgb.cols), uint32_t(rgb.rows), params,
                                 std::vector<uint32_t>(kCells.begin(), kCells.end()), outputs);
            gpu::GpuTimer timer(ctx(), 16);
            testing::runField(ctx(), input, field, rgb, timer);
            const cv::Mat gpu = field.magnitude();
            const auto results = timer.results();
            const bool pulled = std::any_of(results.begin(), results.end(),
                                            [](const auto& pass) { return pass.first == "pyramid_pull"; });
            EXPECT_EQ(pulled, !alone);
            if (alone) {
                EXPECT_THROW(field.pyramid(), Error);
            }

            cv::Mat rgbF, luma, blurred, gx, gy, expected;
            rgb.convertTo(rgbF, CV_32FC3, 1.0 / 255.0);
            cv::transform(rgbF, luma, cv::Matx13f(0.299f, 0.587f, 0.114f));
            blurred = luma;
            if (sigma > 0.f) {
                const int radius = int(std::ceil(3.f * sigma));
                cv::Mat kernel(2 * radius + 1, 1, CV_64F);
                for (int i = -radius; i <= radius; ++i)
                    kernel.at<double>(i + radius) = std::exp(-0.5 * i * i / (sigma * sigma));
                kernel /= cv::sum(kernel)[0];
                cv::sepFilter2D(luma, blurred, CV_32F, kernel, kernel, {-1, -1}, 0, cv::BORDER_REPLICATE);
            }
            cv::Sobel(blurred, gx, CV_32F, 1, 0, 3, 1, 0, cv::BORDER_REPLICATE);
            cv::Sobel(blurred, gy, CV_32F, 0, 1, 3, 1, 0, cv::BORDER_REPLICATE);
            cv::magnitude(gx, gy, expected);
            ASSERT_EQ(gpu.size(), expected.size());
            double worst = 0;
            cv::minMaxLoc(cv::abs(gpu - expected), nullptr, &worst);
            EXPECT_LT(worst, 2e-4);
        }
}

TEST_F(GpuTest, LargeFlatRegionGetsNoHoles) {
    // Left two thirds flat grey, right third a real photo: the flat part has no edge at all.
    cv::Mat photo = testing::loadPhoto("baboon.jpg", {200, 480});
    cv::Mat rgb(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
    photo.copyTo(rgb(cv::Rect(440, 0, 200, 480)));
    GpuField f = runGpu(ctx(), rgb, FieldParams{});
    const TensorLevel& base = f.pyramid.levels[0];
    size_t fromEdges = 0;
    for (size_t i = 0; i < base.tensor.size(); ++i) {
        ASSERT_NE(base.source[i], TensorSource::None) << "region " << i << " has no tensor";
        ASSERT_TRUE(std::isfinite(base.tensor[i].x) && std::isfinite(base.tensor[i].y));
        ASSERT_GT(glm::length(base.tensor[i]), 0.f) << "region " << i << " has a zero tensor";
        fromEdges += base.source[i] == TensorSource::Edges;
    }
    EXPECT_LT(fromEdges, base.tensor.size() / 2) << "the flat part should be filled by pull-push, not by edges";
    for (const DetailMap& d : f.detail) EXPECT_EQ(d.atPixel({100.f, 240.f}), DetailClass::Textureless);
}

TEST_F(GpuTest, FieldFollowsASyntheticEdgeNearAndFar) {
    // A vertical edge (dark left, bright right): the gradient is horizontal, so strokes run
    // vertically along it, and pull-push carries that direction into the flat areas around it.
    cv::Mat rgb(256, 320, CV_8UC3, cv::Scalar(40, 40, 40));
    rgb(cv::Rect(160, 0, 160, 256)).setTo(cv::Scalar(220, 220, 220));
    GpuField f = runGpu(ctx(), rgb, FieldParams{});
    for (int level = 0; level < 3; ++level)
        for (float x : {158.f, 162.f, 100.f, 20.f, 300.f}) {
            glm::vec2 d = f.pyramid.strokeDirection(level, {x, 128.f});
            EXPECT_GT(std::abs(d.y), 0.99f) << "level " << level << " x " << x << " direction " << d.x << "," << d.y;
        }
    // The same edge turned by 90 degrees gives horizontal strokes.
    cv::Mat turned;
    cv::rotate(rgb, turned, cv::ROTATE_90_CLOCKWISE);
    GpuField g = runGpu(ctx(), turned, FieldParams{});
    glm::vec2 d = g.pyramid.strokeDirection(0, {128.f, 158.f});
    EXPECT_GT(std::abs(d.x), 0.99f);
}

TEST_F(GpuTest, DiagonalEdgeGivesADiagonalField) {
    cv::Mat rgb(256, 256, CV_8UC3, cv::Scalar(30, 30, 30));
    std::vector<cv::Point> tri = {{0, 0}, {255, 0}, {0, 255}};
    cv::fillConvexPoly(rgb, tri, cv::Scalar(230, 230, 230));
    GpuField f = runGpu(ctx(), rgb, FieldParams{});
    glm::vec2 d = f.pyramid.strokeDirection(0, {128.f, 128.f});
    // The edge runs from (255, 0) to (0, 255): direction ±(1, -1)/√2.
    EXPECT_NEAR(std::abs(d.x), std::sqrt(0.5f), 0.03f);
    EXPECT_LT(d.x * d.y, 0.f);
}

}  // namespace
}  // namespace impasto

TEST(PyramidLayout, HalvesToOneByOneAndRefusesAnEmptyFrame) {
    const std::vector<impasto::PyramidLevelLayout> levels = impasto::pyramidLayout(100, 30, 8);
    ASSERT_EQ(levels.size(), 5u);  // 13x4, 7x2, 4x1, 2x1, 1x1
    EXPECT_EQ(levels[0].width, 13u);
    EXPECT_EQ(levels[0].height, 4u);
    EXPECT_EQ(levels[1].offset, 52u);
    EXPECT_EQ(levels.back().width, 1u);
    EXPECT_EQ(levels.back().height, 1u);
    EXPECT_THROW(impasto::pyramidLayout(0, 30, 8), impasto::Error);
    EXPECT_THROW(impasto::pyramidLayout(100, 0, 8), impasto::Error);
    EXPECT_THROW(impasto::pyramidLayout(100, 30, 0), impasto::Error);
}

// halfAngleDirection and strokeDirectionOf take the half angle by algebra: the direction, and its sign,
// that atan2 / sin / cos give, on every side of the circle and at its seams (b = +-0, a < 0).
TEST(TensorDirection, HalfAngleWithoutTrigonometryAgreesWithAtan2) {
    const auto half = [](glm::vec2 t) {
        const float theta = 0.5f * std::atan2(t.y, t.x);
        return glm::vec2(std::cos(theta), std::sin(theta));
    };
    const auto byAngle = [&](glm::vec2 t) {
        const glm::vec2 h = half(t);
        return glm::vec2(-h.y, h.x);
    };
    std::vector<glm::vec2> tensors{{1.f, 0.f},   {-1.f, 0.f},   {-1.f, -0.f},   {0.f, 1.f},    {0.f, -1.f},
                                   {-1.f, 1e-6f}, {-1.f, -1e-6f}, {1e-4f, 1e-7f}, {-3.f, 4.f},   {-3.f, -4.f},
                                   {2e-5f, 0.f},  {-2e-5f, -0.f}, {1e3f, -1e3f},  {0.f, -0.f}};
    for (int i = 0; i < 360; ++i) {
        const float a = float(i) * 3.14159265f / 180.f;
        tensors.emplace_back(0.37f * std::cos(a), 0.37f * std::sin(a));
    }
    for (const glm::vec2 t : tensors) {
        const glm::vec2 d = impasto::strokeDirectionOf(t), h = impasto::halfAngleDirection(t);
        EXPECT_NEAR(glm::length(d), 1.f, 1e-6f);
        EXPECT_NEAR(glm::length(h), 1.f, 1e-6f);
        if (glm::dot(t, t) < 1e-20f) {
            EXPECT_EQ(d, glm::vec2(1.f, 0.f));
            EXPECT_EQ(h, glm::vec2(1.f, 0.f));
            continue;
        }
        const glm::vec2 want = byAngle(t), wantHalf = half(t);
        EXPECT_NEAR(d.x, want.x, 2e-6f) << t.x << "," << t.y;
        EXPECT_NEAR(d.y, want.y, 2e-6f) << t.x << "," << t.y;
        EXPECT_NEAR(h.x, wantHalf.x, 2e-6f) << t.x << "," << t.y;
        EXPECT_NEAR(h.y, wantHalf.y, 2e-6f) << t.x << "," << t.y;
    }
}
