// The host side of the tensor field (HostTensorField, what a CPU driver runs) against the Vulkan
// compute passes (GpuTensorField) on the same frames: the impressionist style's two fields, the
// clipping edges (blur + Sobel magnitude) and the orientation pyramid (wider blur, threshold with
// hysteresis kept over frames, regions of 2 px, fill, pull, push), and the curly style's defaults.
//
// Tolerance: both sides do the same float operations, but the driver's compiler may fuse multiply-adds,
// its exp differs in the last bits and the blurs sum their taps in another order, so the luminance
// differs by ~1e-7, which a region whose tensors nearly cancel magnifies. Magnitudes agree within 1e-5
// (P is at most ~5.7 on luminance in [0, 1]); of every pyramid level at least 99.9% of the entries come
// from the same step (a pixel on the threshold may tip), 99.5% agree within 1e-3 (unit tensors: 0.03
// degrees of direction), two entries more on the small top levels, and every one within 0.05 (1.4
// degrees).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>
#include <opencv2/imgproc.hpp>

#include "field/gpu_tensor_field.hpp"
#include "field/host_tensor_field.hpp"
#include "frame/frame_input.hpp"
#include "gpu/timestamps.hpp"
#include "support/field_run.hpp"
#include "support/gpu_test.hpp"

namespace impasto {
namespace {

using testing::GpuTest;

// The impressionist style's fields at its defaults (frame/impressionist_stages.cpp).
FieldParams clipParams() {
    FieldParams f;
    f.blurSigma = 1.5f;
    f.edgeThreshold = 0.f;
    return f;
}

FieldParams orientParams() {
    FieldParams f;
    f.blurSigma = 1.5f + 4.f / (2.f * std::sqrt(3.f));
    f.edgeThreshold = 3.f / 255.f;
    f.edgeHysteresis = 0.25f;
    f.regionPx = 2;
    return f;
}

// Both sides over the same frames, frame after frame (the verdicts carried by each side).
class BothSides {
public:
    BothSides(gpu::Context& ctx, uint32_t w, uint32_t h, const FieldParams& params, FieldOutputs outputs,
              const std::vector<uint32_t>& layerCellPx = {})
        : ctx_(ctx),
          input_(ctx, w, h, 1),
          gpu_(ctx, input_.buffer(), w, h, params, layerCellPx, outputs),
          host_(w, h, params, outputs, layerCellPx) {}

    void run(const cv::Mat& rgb) {
        gpu::GpuTimer timer(ctx_, 32);
        testing::runField(ctx_, input_, gpu_, rgb, timer);
        host_.compute(fieldLuminance(rgb));
    }

    GpuTensorField& gpu() { return gpu_; }
    HostTensorField& host() { return host_; }

private:
    gpu::Context& ctx_;
    FrameInput input_;
    GpuTensorField gpu_;
    HostTensorField host_;
};

void expectSameMagnitude(const cv::Mat& gpu, const cv::Mat& host) {
    ASSERT_EQ(gpu.size(), host.size());
    double maxDiff = cv::norm(gpu, host, cv::NORM_INF), maxP = cv::norm(gpu, cv::NORM_INF);
    EXPECT_GT(maxP, 0.05) << "a photo has edges";
    EXPECT_LE(maxDiff, 1e-5) << "largest P " << maxP;
}

void expectSamePyramid(const TensorPyramid& gpu, const TensorPyramid& host) {
    ASSERT_EQ(gpu.levels.size(), host.levels.size());
    ASSERT_GT(gpu.levels.size(), 3u);
    for (size_t k = 0; k < gpu.levels.size(); ++k) {
        const TensorLevel& g = gpu.levels[k];
        const TensorLevel& h = host.levels[k];
        ASSERT_EQ(g.width, h.width);
        ASSERT_EQ(g.height, h.height);
        EXPECT_EQ(g.regionPx, h.regionPx);
        size_t sameSource = 0, close = 0, fromEdges = 0;
        float worst = 0.f;
        for (size_t i = 0; i < g.tensor.size(); ++i) {
            const float d = glm::length(g.tensor[i] - h.tensor[i]);
            worst = std::max(worst, d);
            if (d <= 1e-3f) ++close;
            if (g.source[i] == h.source[i]) ++sameSource;
            if (h.source[i] == TensorSource::Edges) ++fromEdges;
            EXPECT_NE(h.source[i], TensorSource::None) << "a hole at level " << k << " entry " << i;
        }
        // On the few entries of the top levels: at most two may be off.
        EXPECT_GE(double(sameSource) + 2.0, 0.999 * double(g.tensor.size()))
            << "level " << k << ": " << sameSource << " of " << g.tensor.size() << " from the same step";
        EXPECT_GE(double(close) + 2.0, 0.995 * double(g.tensor.size()))
            << "level " << k << ": " << close << " of " << g.tensor.size() << " within 1e-3";
        EXPECT_LE(worst, 0.05f) << "level " << k;
        if (k == 0) {
            // The base has both kinds: regions with edges, and flat ones the fill and push reach.
            EXPECT_GT(fromEdges, g.tensor.size() / 10);
            EXPECT_LT(fromEdges, g.tensor.size());
        }
    }
}

class HostFieldOnPhoto : public GpuTest, public ::testing::WithParamInterface<const char*> {};

TEST_P(HostFieldOnPhoto, ClippingMagnitudeMatchesTheGpu) {
    cv::Mat rgb;
    cv::resize(testing::loadPhoto(GetParam()), rgb, cv::Size(317, 239), 0, 0, cv::INTER_AREA);  // odd sides
    BothSides sides(ctx(), uint32_t(rgb.cols), uint32_t(rgb.rows), clipParams(), FieldOutputs::Magnitude);
    sides.run(rgb);
    expectSameMagnitude(sides.gpu().magnitude(), sides.host().magnitude());
}

TEST_P(HostFieldOnPhoto, OrientationPyramidMatchesTheGpuFrameAfterFrame) {
    cv::Mat photo;
    cv::resize(testing::loadPhoto(GetParam()), photo, cv::Size(331, 247), 0, 0, cv::INTER_AREA);
    BothSides sides(ctx(), uint32_t(photo.cols), uint32_t(photo.rows), orientParams(), FieldOutputs::PyramidAndMagnitude);
    // A pan with noise: the hysteresis keeps the verdicts of the frame before on each side.
    cv::RNG rng(7);
    for (int frame = 0; frame < 3; ++frame) {
        SCOPED_TRACE("frame " + std::to_string(frame));
        cv::Mat shifted, noise(photo.size(), CV_16SC3), rgb;
        const cv::Matx23f pan(1, 0, float(frame) * 1.5f, 0, 1, float(frame) * 0.5f);
        cv::warpAffine(photo, shifted, pan, photo.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
        rng.fill(noise, cv::RNG::NORMAL, 0, 3);
        cv::Mat wide;
        shifted.convertTo(wide, CV_16SC3);
        cv::add(wide, noise, wide);
        wide.convertTo(rgb, CV_8UC3);
        if (frame == 2) {
            // A new threshold, as the noise measured on a frame sets it.
            sides.gpu().setEdgeThreshold(5.f / 255.f);
            sides.host().setEdgeThreshold(5.f / 255.f);
        }
        sides.run(rgb);
        expectSameMagnitude(sides.gpu().magnitude(), sides.host().magnitude());
        expectSamePyramid(sides.gpu().pyramid(), sides.host().pyramid());
    }
    // Forgetting the verdicts on both sides: the next frame is judged on its own, alike.
    sides.gpu().forgetVerdicts();
    sides.host().forgetVerdicts();
    sides.run(photo);
    expectSamePyramid(sides.gpu().pyramid(), sides.host().pyramid());
}

// Every layer's regions: the same sides, their mean P within 1e-5 (the sums' order differs), so the
// same class but where a mean sits that close to a threshold.
void expectSameDetail(const std::vector<DetailMap>& gpu, const std::vector<DetailMap>& host, const FieldParams& params) {
    ASSERT_EQ(gpu.size(), host.size());
    for (size_t k = 0; k < gpu.size(); ++k) {
        const DetailMap& g = gpu[k];
        const DetailMap& h = host[k];
        ASSERT_EQ(g.width, h.width);
        ASSERT_EQ(g.height, h.height);
        EXPECT_EQ(g.cellPx, h.cellPx);
        size_t classes[3] = {0, 0, 0};
        for (size_t i = 0; i < g.cls.size(); ++i) {
            const float mean = g.meanMagnitude[i];
            EXPECT_NEAR(mean, h.meanMagnitude[i], 1e-5f) << "layer " << k << " region " << i;
            const bool atThreshold = std::abs(mean - params.detailMiddle) <= 1e-5f || std::abs(mean - params.detailHigh) <= 1e-5f;
            if (!atThreshold) {
                EXPECT_EQ(g.cls[i], h.cls[i]) << "layer " << k << " region " << i << ", mean " << mean;
            }
            ++classes[size_t(h.cls[i])];
        }
        // A photo has regions of every class.
        for (size_t c : classes) EXPECT_GT(c, 0u) << "layer " << k;
    }
}

TEST_P(HostFieldOnPhoto, CurlyDefaultsMatchTheGpu) {
    // No blur (the Sobel pass reads the frame) and 4 px regions summed by the Sobel pass itself; the
    // default layers' detail maps (odd and even cells), and a frame whose sides no cell divides.
    for (const cv::Size size : {cv::Size(), cv::Size(337, 251)}) {
        cv::Mat rgb = testing::loadPhoto(GetParam());
        if (!size.empty()) cv::resize(rgb, rgb, size, 0, 0, cv::INTER_AREA);
        SCOPED_TRACE(std::to_string(rgb.cols) + "x" + std::to_string(rgb.rows));
        const FieldParams params;
        BothSides sides(ctx(), uint32_t(rgb.cols), uint32_t(rgb.rows), params, FieldOutputs::Pyramid, {14, 12, 6, 7});
        sides.run(rgb);
        expectSamePyramid(sides.gpu().pyramid(), sides.host().pyramid());
        expectSameDetail(sides.gpu().detailMaps(), sides.host().detailMaps(), params);
    }
}

INSTANTIATE_TEST_SUITE_P(RealPhotos, HostFieldOnPhoto, ::testing::Values("fruits.jpg", "baboon.jpg", "building.jpg"));

TEST(HostTensorField, BlurIsTheNormalisedTruncatedGaussianWithClampedBorders) {
    // A single bright pixel at the left border: the blur spreads it by the kernel, the part past the
    // border folding back onto it (clamped), and keeps the total where nothing leaves the frame.
    cv::Mat impulse = cv::Mat::zeros(1, 40, CV_32F);
    impulse.at<float>(0, 20) = 1.f;
    const cv::Mat row = blurLuminance(impulse, 2.f);
    const int radius = blurRadius(2.f);
    EXPECT_EQ(radius, 6);
    double sum = 0.0;
    for (int i = -radius; i <= radius; ++i) sum += std::exp(-i * i / 8.0);
    for (int x = 0; x < 40; ++x) {
        const int d = std::abs(x - 20);
        const double expected = d <= radius ? std::exp(-d * d / 8.0) / sum : 0.0;
        EXPECT_NEAR(row.at<float>(0, x), expected, 1e-6) << "x " << x;
    }
    EXPECT_NEAR(cv::sum(row)[0], 1.0, 1e-5);
    // At the border the taps before it read the border pixel: x = 0 takes the weights of i <= 0.
    cv::Mat edge = cv::Mat::zeros(1, 40, CV_32F);
    edge.at<float>(0, 0) = 1.f;
    double before = 0.0;
    for (int i = -radius; i <= 0; ++i) before += std::exp(-i * i / 8.0);
    EXPECT_NEAR(blurLuminance(edge, 2.f).at<float>(0, 0), before / sum, 1e-6);
}

}  // namespace
}  // namespace impasto
