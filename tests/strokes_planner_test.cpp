// Planning all curly strokes of a still (Chen 2011 §3, §3.2.1, §3.3) on a real photo, with a
// tensor field built on the CPU here so that no device is needed.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "base/error.hpp"
#include "paint/stroke_quads.hpp"
#include "strokes/curly_evolution.hpp"
#include "strokes/curly_planner.hpp"
#include "strokes/parallel_tasks.hpp"

using namespace impasto;

namespace {

const char* kFruits = "/usr/share/doc/opencv-doc/examples/data/fruits.jpg";

struct CpuField {
    TensorPyramid pyramid;
    std::vector<DetailMap> detail;
};

// A plain stand-in for the GPU field: Sobel tensors (Chen 2011 eq. 1-5) summed per region, 2x2
// sums up to 1x1, holes filled from the level above, each region normalised.
TensorPyramid cpuPyramid(const cv::Mat& magnitude, const cv::Mat& gx, const cv::Mat& gy,
                         const FieldParams& fp) {
    TensorPyramid f;
    f.imageWidth = magnitude.cols;
    f.imageHeight = magnitude.rows;
    TensorLevel base;
    base.regionPx = float(fp.regionPx);
    base.width = (magnitude.cols + fp.regionPx - 1) / fp.regionPx;
    base.height = (magnitude.rows + fp.regionPx - 1) / fp.regionPx;
    base.tensor.assign(size_t(base.width * base.height), glm::vec2(0));
    for (int y = 0; y < magnitude.rows; ++y) {
        for (int x = 0; x < magnitude.cols; ++x) {
            float p = magnitude.at<float>(y, x);
            if (p < fp.edgeThreshold) continue;
            float a = gx.at<float>(y, x), b = gy.at<float>(y, x);
            base.tensor[size_t((y / fp.regionPx) * base.width + x / fp.regionPx)] +=
                glm::vec2(a * a - b * b, 2.f * a * b) / p;
        }
    }
    f.levels.push_back(base);
    while (f.levels.back().width > 1 || f.levels.back().height > 1) {
        const TensorLevel& lo = f.levels.back();
        TensorLevel hi;
        hi.regionPx = lo.regionPx * 2.f;
        hi.width = (lo.width + 1) / 2;
        hi.height = (lo.height + 1) / 2;
        hi.tensor.assign(size_t(hi.width * hi.height), glm::vec2(0));
        for (int y = 0; y < lo.height; ++y)
            for (int x = 0; x < lo.width; ++x)
                hi.tensor[size_t((y / 2) * hi.width + x / 2)] += lo.at(x, y);
        f.levels.push_back(hi);
    }
    for (size_t l = f.levels.size(); l-- > 0;) {
        TensorLevel& lv = f.levels[l];
        for (int y = 0; y < lv.height; ++y) {
            for (int x = 0; x < lv.width; ++x) {
                glm::vec2& t = lv.tensor[size_t(y * lv.width + x)];
                if (glm::length(t) < 1e-6f && l + 1 < f.levels.size()) t = f.levels[l + 1].at(x / 2, y / 2);
                if (glm::length(t) > 1e-6f) t = glm::normalize(t);
            }
        }
    }
    return f;
}

// Classes by share of the image rather than absolute thresholds, so the test does not depend on
// the Sobel scale: the busiest quarter of cells is High, the next quarter Middle.
DetailMap cpuDetail(const cv::Mat& magnitude, float cellPx) {
    DetailMap m;
    m.cellPx = cellPx;
    m.width = int(std::ceil(magnitude.cols / cellPx));
    m.height = int(std::ceil(magnitude.rows / cellPx));
    m.meanMagnitude.assign(size_t(m.width * m.height), 0.f);
    std::vector<int> count(m.meanMagnitude.size(), 0);
    for (int y = 0; y < magnitude.rows; ++y)
        for (int x = 0; x < magnitude.cols; ++x) {
            size_t i = size_t(int(y / cellPx) * m.width + int(x / cellPx));
            m.meanMagnitude[i] += magnitude.at<float>(y, x);
            ++count[i];
        }
    for (size_t i = 0; i < count.size(); ++i) m.meanMagnitude[i] /= float(std::max(count[i], 1));
    std::vector<float> sorted = m.meanMagnitude;
    std::sort(sorted.begin(), sorted.end());
    float middle = sorted[sorted.size() / 2], high = sorted[sorted.size() * 3 / 4];
    for (float v : m.meanMagnitude)
        m.cls.push_back(v >= high ? DetailClass::High : v >= middle ? DetailClass::Middle
                                                                    : DetailClass::Textureless);
    return m;
}

CpuField cpuField(const cv::Mat& rgb8, const CurlyParams& params) {
    cv::Mat grey, gx, gy, magnitude;
    cv::cvtColor(rgb8, grey, cv::COLOR_RGB2GRAY);
    grey.convertTo(grey, CV_32F, 1.0 / 255.0);
    cv::Sobel(grey, gx, CV_32F, 1, 0, 3);
    cv::Sobel(grey, gy, CV_32F, 0, 1, 3);
    cv::magnitude(gx, gy, magnitude);
    CpuField f;
    f.pyramid = cpuPyramid(magnitude, gx, gy, params.field);
    for (const LayerParams& l : params.layers) f.detail.push_back(cpuDetail(magnitude, l.cellPx));
    return f;
}

cv::Mat loadRgb(cv::Size size = {}) {
    cv::Mat bgr = cv::imread(kFruits, cv::IMREAD_COLOR), rgb;
    if (bgr.empty()) return rgb;
    if (size.area() > 0) cv::resize(bgr, bgr, size, 0, 0, cv::INTER_AREA);
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    return rgb;
}

bool sameStrokes(const std::vector<Stroke>& a, const std::vector<Stroke>& b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (a[i].id != b[i].id || a[i].layer != b[i].layer || a[i].controlPoints != b[i].controlPoints ||
            a[i].colour != b[i].colour || a[i].brush != b[i].brush || a[i].widthPx != b[i].widthPx)
            return false;
    return true;
}

class PlannerOnFruits : public ::testing::Test {
protected:
    void SetUp() override {
        rgb = loadRgb();
        if (rgb.empty()) GTEST_SKIP() << kFruits << " missing (apt-get install opencv-doc)";
        params = defaultParams().curly;
        field = cpuField(rgb, params);
        strokes = planCurlyStrokes(rgb, field.pyramid, field.detail, params, 7, &stats);
    }
    cv::Mat rgb;
    CurlyParams params;
    CpuField field;
    PlanStats stats;
    std::vector<Stroke> strokes;
};

}  // namespace

TEST_F(PlannerOnFruits, StrokesAreWellFormed) {
    ASSERT_FALSE(strokes.empty());
    int previousLayer = 0;
    for (size_t i = 0; i < strokes.size(); ++i) {
        const Stroke& s = strokes[i];
        EXPECT_EQ(s.id, uint32_t(i));  // unique, sequential, in drawing order
        EXPECT_GE(s.layer, previousLayer);
        previousLayer = s.layer;
        const LayerParams& l = params.layers[size_t(s.layer)];
        EXPECT_EQ(s.widthPx, l.widthPx);
        EXPECT_LT(s.brush, uint32_t(params.brushCount));
        EXPECT_EQ(s.opacity, 1.f);
        ASSERT_FALSE(s.controlPoints.empty());
        EXPECT_LE(s.controlPoints.size(), size_t(l.maxSteps) + 1);
        for (glm::vec2 p : s.controlPoints) {
            EXPECT_TRUE(p.x >= 0 && p.y >= 0 && p.x < rgb.cols && p.y < rgb.rows);
        }
        for (int c = 0; c < 3; ++c) EXPECT_TRUE(s.colour[c] >= 0.f && s.colour[c] <= 1.f);
    }
    // Brushes are all in use.
    std::vector<int> brushUse(size_t(params.brushCount), 0);
    for (const Stroke& s : strokes) ++brushUse[s.brush];
    for (int n : brushUse) EXPECT_GT(n, 0);
}

TEST_F(PlannerOnFruits, StatsAddUp) {
    int total = 0, reasons = 0;
    for (size_t l = 0; l < params.layers.size(); ++l) {
        total += stats.strokesPerLayer[l];
        int expected = stats.anchorsPerLayer[l] - stats.skippedPaintedPerLayer[l] +
                       (l == 0 ? stats.gapFillStrokes : 0);
        EXPECT_EQ(stats.strokesPerLayer[l], expected) << l;
        EXPECT_GT(stats.strokesPerLayer[l], 0) << l;
        EXPECT_GE(stats.controlPointsPerLayer[l], stats.strokesPerLayer[l]);
    }
    for (int n : stats.stopReasons) reasons += n;
    EXPECT_EQ(total, int(strokes.size()));
    EXPECT_EQ(reasons, int(strokes.size()));
    int skipped = 0;
    for (int n : stats.skippedPaintedPerLayer) skipped += n;
    EXPECT_GT(skipped, 0) << "painted marking never saved a stroke";
    std::printf("strokes per layer:");
    for (int n : stats.strokesPerLayer) std::printf(" %d", n);
    std::printf("  gap fills %d  skipped:", stats.gapFillStrokes);
    for (int n : stats.skippedPaintedPerLayer) std::printf(" %d", n);
    std::printf("\nstop reasons:");
    for (int r = 0; r < TraceResult::kStopReasonCount; ++r)
        std::printf(" %s %d", toString(TraceResult::StopReason(r)), stats.stopReasons[size_t(r)]);
    std::printf("\n");
}

TEST_F(PlannerOnFruits, FineLayersStayInDetailedRegionsCoarseCrosses) {
    for (const Stroke& s : strokes) {
        const LayerParams& l = params.layers[size_t(s.layer)];
        for (glm::vec2 p : s.controlPoints)
            ASSERT_GE(field.detail[size_t(s.layer)].atPixel(p), l.minDetail)
                << "layer " << s.layer << " stroke " << s.id << " at " << p.x << "," << p.y;
    }
    // Coarse strokes run through regions the finest layer treats as textureless and as detailed.
    const DetailMap& fine = field.detail.back();
    int crossing = 0;
    for (const Stroke& s : strokes) {
        if (s.layer != 0) continue;
        bool flat = false, busy = false;
        for (glm::vec2 p : s.controlPoints) {
            flat |= fine.atPixel(p) == DetailClass::Textureless;
            busy |= fine.atPixel(p) == DetailClass::High;
        }
        crossing += flat && busy;
    }
    EXPECT_GT(crossing, 0);
}

TEST_F(PlannerOnFruits, CoarseLayerCoversEveryPixel) {
    EXPECT_TRUE(stats.coarseCoverageComplete);
    // Recount from the output alone, with the planner's own rule ...
    const LayerParams& coarse = params.layers[0];
    CoverageGrid grid(rgb.cols, rgb.rows, kCoverageCellPx, coarse.cellPx);
    std::vector<CurveSample> line;
    for (const Stroke& s : strokes) {
        if (s.layer != 0) continue;
        strokeCentreLine(s.controlPoints, params, line);
        markPainted(grid, line, s.widthPx);
    }
    EXPECT_TRUE(grid.complete()) << grid.markedCount() << " of " << grid.width() * grid.height();

    // ... and pixel by pixel against the painter's opaque core.
    cv::Mat nearest(rgb.rows, rgb.cols, CV_32F, cv::Scalar(1e9f));
    const float core = kOpaqueCoreFraction * 0.5f * coarse.widthPx;
    for (const Stroke& s : strokes) {
        if (s.layer != 0) continue;
        strokeCentreLine(s.controlPoints, params, line);
        for (size_t i = 0; i < line.size(); ++i) {
            glm::vec2 a = line[i].position, b = line[std::min(i + 1, line.size() - 1)].position;
            int x0 = std::max(0, int(std::min(a.x, b.x) - core)), x1 = std::min(rgb.cols - 1, int(std::max(a.x, b.x) + core));
            int y0 = std::max(0, int(std::min(a.y, b.y) - core)), y1 = std::min(rgb.rows - 1, int(std::max(a.y, b.y) + core));
            glm::vec2 ab = b - a;
            float len2 = glm::dot(ab, ab);
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) {
                    glm::vec2 p(x + 0.5f, y + 0.5f);
                    float t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.f, 1.f) : 0.f;
                    float& d = nearest.at<float>(y, x);
                    d = std::min(d, glm::distance(p, a + t * ab));
                }
        }
    }
    double worst;
    cv::minMaxLoc(nearest, nullptr, &worst);
    EXPECT_LT(worst, core);
}

TEST_F(PlannerOnFruits, SameSeedSameStrokesOtherSeedOthers) {
    std::vector<Stroke> again = planCurlyStrokes(rgb, field.pyramid, field.detail, params, 7);
    EXPECT_TRUE(sameStrokes(strokes, again));
    std::vector<Stroke> other = planCurlyStrokes(rgb, field.pyramid, field.detail, params, 8);
    EXPECT_FALSE(sameStrokes(strokes, other));
    ASSERT_FALSE(other.empty());
    EXPECT_NE(strokes[0].controlPoints[0], other[0].controlPoints[0]);
}

TEST_F(PlannerOnFruits, FixedTessellationAlsoCovers) {
    params.tessellation = Tessellation::Fixed;
    PlanStats s;
    planCurlyStrokes(rgb, field.pyramid, field.detail, params, 3, &s);
    EXPECT_TRUE(s.coarseCoverageComplete);
}

TEST_F(PlannerOnFruits, KeptCentreLinesAreTheSplinesOwnSamples) {
    CurlyStrokeSet set(params, CoherenceParams{}, 7);
    const CurlyFrame frame{rgb, field.pyramid, field.detail, 0};
    set.restart(frame);
    const int layers = int(params.layers.size());
    for (int step = 0; step < 3; ++step) {
        const std::vector<Stroke> drawn = set.drawable();
        const auto lines = set.centreLines();
        ASSERT_EQ(lines.size(), drawn.size());
        ASSERT_FALSE(drawn.empty());
        std::vector<CurveSample> expected;
        for (size_t i = 0; i < drawn.size(); ++i) {
            strokeCentreLine(drawn[i].controlPoints, params, expected);
            ASSERT_EQ(lines[i]->size(), expected.size()) << "stroke " << i << " of step " << step;
            for (size_t k = 0; k < expected.size(); ++k) {
                EXPECT_EQ((*lines[i])[k].position, expected[k].position);
                EXPECT_EQ((*lines[i])[k].tangent, expected[k].tangent);
                EXPECT_EQ((*lines[i])[k].arcLength, expected[k].arcLength);
            }
        }
        // The quads cut from the kept lines are the ones sampling afresh gives, byte for byte.
        QuadBatch given, sampled;
        buildQuads(drawn, layers, params, given, &lines);
        buildQuads(drawn, layers, params, sampled);
        ASSERT_EQ(given.quads.size(), sampled.quads.size());
        EXPECT_EQ(std::memcmp(given.quads.data(), sampled.quads.data(), given.quads.size() * sizeof(QuadInstance)), 0);
        EXPECT_EQ(given.layerStart, sampled.layerStart);

        // The next frame: everything moved 6 px right and 4 down (some strokes leave or retire).
        std::vector<glm::vec2> points = set.trackedPoints();
        for (glm::vec2& p : points) p += glm::vec2(6.f, 4.f);
        set.moveInto(points);
        for (const auto* line : set.centreLines()) EXPECT_TRUE(line->empty());  // they sampled the old points
        set.advance({rgb, field.pyramid, field.detail, step + 1});
    }
    const std::vector<const std::vector<CurveSample>*> tooFew;
    QuadBatch batch;
    EXPECT_THROW(buildQuads(set.drawable(), layers, params, batch, &tooFew), Error);
}

// A video's carried frames: refitting every layer's strokes at once over the threads, and reference
// images made ahead (prepareReferences, as the painter has them made while it tracks), give the
// strokes a single thread making its own gives; references of another image are not taken.
TEST_F(PlannerOnFruits, CarriedFramesAreTheSameOnAnyThreadsAndWithPreparedReferences) {
    std::vector<cv::Mat> frames{rgb};
    std::vector<CpuField> fields{field};
    for (int k = 1; k <= 3; ++k) {
        cv::Mat moved;
        const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 5 * k, 0, 1, 3 * k);
        cv::warpAffine(rgb, moved, shift, rgb.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
        frames.push_back(moved);
        fields.push_back(cpuField(moved, params));
    }
    cv::Mat other;
    cv::GaussianBlur(rgb, other, cv::Size(), 6.0);
    struct Run {
        std::vector<Stroke> strokes;
        std::vector<PlanStats> stats;
    };
    enum Way { Alone, Pooled, Prepared, PreparedOther };
    const auto run = [&](Way way) {
        WorkerPool pool(way == Alone ? 1 : 2);
        UsePool use(pool);
        CurlyStrokeSet set(params, CoherenceParams{}, 7);
        Run r;
        for (size_t i = 0; i < frames.size(); ++i) {
            if (way == Prepared) set.prepareReferences(frames[i]);
            if (way == PreparedOther) set.prepareReferences(other);
            const CurlyFrame frame{frames[i], fields[i].pyramid, fields[i].detail, int(i)};
            PlanStats st;
            if (i == 0) {
                set.restart(frame, &st);
            } else {
                std::vector<glm::vec2> points = set.trackedPoints();
                for (glm::vec2& p : points) p += glm::vec2(5.f, 3.f);
                set.moveInto(points);
                set.advance(frame, &st);
            }
            r.stats.push_back(st);
        }
        r.strokes = set.drawable();
        return r;
    };
    const Run alone = run(Alone);
    ASSERT_GT(alone.stats.back().carriedStrokes, 1000);
    ASSERT_GT(alone.stats.back().reshapedStrokes, 0);
    for (const Way way : {Pooled, Prepared, PreparedOther}) {
        const Run r = run(way);
        EXPECT_TRUE(sameStrokes(r.strokes, alone.strokes)) << "way " << way;
        for (size_t i = 0; i < r.strokes.size() && i < alone.strokes.size(); ++i) {
            EXPECT_EQ(r.strokes[i].opacity, alone.strokes[i].opacity) << "way " << way << ", stroke " << i;
            EXPECT_EQ(r.strokes[i].change, alone.strokes[i].change) << "way " << way << ", stroke " << i;
        }
        for (size_t i = 1; i < r.stats.size(); ++i) {
            const PlanStats &a = alone.stats[i], &b = r.stats[i];
            EXPECT_EQ(b.carriedStrokes, a.carriedStrokes) << "way " << way << ", frame " << i;
            EXPECT_EQ(b.reshapedStrokes, a.reshapedStrokes) << "way " << way << ", frame " << i;
            EXPECT_EQ(b.bornStrokes, a.bornStrokes) << "way " << way << ", frame " << i;
            EXPECT_EQ(b.retiredDensity, a.retiredDensity) << "way " << way << ", frame " << i;
            EXPECT_EQ(b.stopReasons, a.stopReasons) << "way " << way << ", frame " << i;
            EXPECT_EQ(b.strokesPerLayer, a.strokesPerLayer) << "way " << way << ", frame " << i;
        }
    }
}

TEST(Planner, SyntheticHalfTexturedImage) {
    // Left half: busy stripes; right half: flat. Every layer's map says so.
    const int w = 160, h = 120;
    cv::Mat rgb(h, w, CV_8UC3, cv::Scalar(90, 140, 60));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w / 2; ++x)
            if ((x + y / 3) % 6 < 3) rgb.at<cv::Vec3b>(y, x) = cv::Vec3b(200, 190, 40);
    CurlyParams params = defaultParams().curly;
    CpuField field = cpuField(rgb, params);
    for (size_t l = 0; l < params.layers.size(); ++l) {
        DetailMap& m = field.detail[l];
        for (int y = 0; y < m.height; ++y)
            for (int x = 0; x < m.width; ++x)
                m.cls[size_t(y * m.width + x)] =
                    (x + 1) * m.cellPx <= w / 2 ? DetailClass::High : DetailClass::Textureless;
    }
    PlanStats stats;
    std::vector<Stroke> strokes = planCurlyStrokes(rgb, field.pyramid, field.detail, params, 1, &stats);
    int coarseRight = 0, fine = 0;
    for (const Stroke& s : strokes) {
        if (s.layer == 0) {
            for (glm::vec2 p : s.controlPoints) coarseRight += p.x > w / 2 + 10;
            continue;
        }
        ++fine;
        for (glm::vec2 p : s.controlPoints) EXPECT_LT(p.x, w / 2.f) << "layer " << s.layer;
    }
    EXPECT_GT(fine, 0);
    EXPECT_GT(coarseRight, 0);
    EXPECT_TRUE(stats.coarseCoverageComplete);

    // Without maps every layer paints everywhere.
    std::vector<Stroke> free = planCurlyStrokes(rgb, field.pyramid, {}, params, 1);
    EXPECT_GT(free.size(), strokes.size());
}

TEST(Planner, EmptyInputsGiveNoStrokes) {
    CurlyParams params = defaultParams().curly;
    TensorPyramid none;
    EXPECT_TRUE(planCurlyStrokes(cv::Mat(), none, {}, params, 1).empty());
    params.layers.clear();
    EXPECT_TRUE(planCurlyStrokes(cv::Mat(8, 8, CV_8UC3), none, {}, params, 1).empty());
}

TEST(Planner, SpeedAt1024x768) {
    cv::Mat rgb = loadRgb({1024, 768});
    if (rgb.empty()) GTEST_SKIP() << kFruits << " missing";
    CurlyParams params = defaultParams().curly;
    CpuField field = cpuField(rgb, params);
    // The budget is for one core: keep OpenCV's blur from borrowing others.
    const int threads = cv::getNumThreads();
    cv::setNumThreads(1);
    double best = 1e9;
    size_t count = 0;
    for (int i = 0; i < 3; ++i) {
        auto t0 = std::chrono::steady_clock::now();
        count = planCurlyStrokes(rgb, field.pyramid, field.detail, params, 5).size();
        auto t1 = std::chrono::steady_clock::now();
        best = std::min(best, std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    cv::setNumThreads(threads);
    std::printf("planCurlyStrokes 1024x768: %zu strokes, best of 3 %.1f ms\n", count, best);
    RecordProperty("plan_ms", int(best));
    EXPECT_LT(best, 2000.0);  // a sanity bound only: shared CI machines and Debug builds vary
}
