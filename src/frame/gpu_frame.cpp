#include "frame/gpu_frame.hpp"

namespace impasto {

void collectGpuTimes(const gpu::GpuTimer& timer, FrameResult& result) {
    for (auto& [pass, ms] : timer.results()) {
        result.passesMs[pass] += ms;
        const char* stage = pass == "painting"                                ? "painting"
                            : pass == "readback" || pass == "readback_field" ? "readback"
                                                                              : "tensor_field";
        result.stagesMs[stage] += ms;
    }
}

void paintAndRead(gpu::CommandRecorder& recorder, gpu::GpuTimer& timer, StrokeRenderer& renderer,
                  const QuadBatch& batch, glm::vec3 canvas, FrameResult& result) {
    renderer.setQuads(batch);
    VkCommandBuffer cmd = recorder.begin();
    timer.reset(cmd);
    renderer.record(cmd, timer, canvas);
    recorder.submitAndWait("painting");
    collectGpuTimes(timer, result);
    auto t0 = FrameClock::now();
    result.painting = renderer.readback();
    result.stagesMs["readback"] += msSince(t0);
}

}  // namespace impasto
