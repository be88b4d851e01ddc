#include "frame/curly_painter.hpp"

#include <chrono>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "paint/brushes.hpp"
#include "strokes/curly_planner.hpp"

namespace impasto {
namespace {

std::vector<uint32_t> layerCells(const CurlyParams& p) {
    std::vector<uint32_t> cells;
    for (const LayerParams& l : p.layers) cells.push_back(uint32_t(std::max(1.f, std::round(l.cellPx))));
    return cells;
}

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// GPU passes by stage: the tensor field passes, the stroke pass, and the copies back to the host.
const char* stageOfPass(const std::string& pass) {
    if (pass == "painting") return "painting";
    if (pass == "readback" || pass == "readback_field") return "readback";
    return "tensor_field";
}

}  // namespace

CurlyPainter::CurlyPainter(const gpu::Context& ctx, uint32_t width, uint32_t height, const PaintParams& params)
    : ctx_(ctx),
      width_(width),
      height_(height),
      params_(params),
      recorder_(ctx),
      timer_(ctx, 32),
      field_(ctx, width, height, params.curly.field, layerCells(params.curly)),
      renderer_(ctx, width, height, makeBrushAtlas(std::max(1, params.curly.brushCount)), params.curly.light) {}

FrameResult CurlyPainter::paint(const cv::Mat& rgb8) {
    auto start = std::chrono::steady_clock::now();
    FrameResult result;
    result.stagesMs = {{"tensor_field", 0}, {"tracking", 0}, {"warping", 0},
                       {"tracing", 0},      {"painting", 0}, {"readback", 0}};
    auto collect = [&] {
        for (auto& [pass, ms] : timer_.results()) {
            result.passesMs[pass] += ms;
            result.stagesMs[stageOfPass(pass)] += ms;
        }
    };

    // 1. Tensor field (GPU).
    cv::Mat rgba;
    cv::cvtColor(rgb8, rgba, cv::COLOR_RGB2RGBA);
    field_.upload(rgba);
    VkCommandBuffer cmd = recorder_.begin();
    timer_.reset(cmd);
    field_.record(cmd, timer_);
    recorder_.submitAndWait("tensor field");
    collect();
    auto t0 = std::chrono::steady_clock::now();
    result.field = field_.pyramid();
    result.detail = field_.detailMaps();
    result.stagesMs["readback"] += msSince(t0);

    // 2. Strokes (CPU): trace, then tessellate into subcurve quads.
    t0 = std::chrono::steady_clock::now();
    result.strokes = planCurlyStrokes(rgb8, result.field, result.detail, params_.curly, params_.seed, &result.plan);
    QuadBatch batch = buildQuads(result.strokes, int(params_.curly.layers.size()), params_.curly);
    result.stagesMs["tracing"] += msSince(t0);
    for (size_t l = 0; l + 1 < batch.layerStart.size(); ++l)
        result.quadsPerLayer.push_back(batch.layerStart[l + 1] - batch.layerStart[l]);

    // 3. Paint (GPU) and read the canvas back.
    renderer_.setQuads(batch);
    cmd = recorder_.begin();
    timer_.reset(cmd);
    renderer_.record(cmd, timer_, params_.canvas);
    recorder_.submitAndWait("painting");
    collect();
    t0 = std::chrono::steady_clock::now();
    result.painting = renderer_.readback();
    result.stagesMs["readback"] += msSince(t0);
    result.totalMs = msSince(start);
    return result;
}

}  // namespace impasto
