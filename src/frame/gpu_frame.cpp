#include "frame/gpu_frame.hpp"

namespace impasto {

void collectGpuTimes(const gpu::GpuTimer& timer, FrameResult& result) {
    for (auto& [pass, ms] : timer.results()) {
        result.passesMs[pass] += ms;
        const char* stage = pass == "painting"                                                 ? "painting"
                            : pass == "readback" || pass == "readback_field" || pass == "output" ? "readback"
                                                                                                 : "tensor_field";
        result.stagesMs[stage] += ms;
    }
}

void paintAndRead(gpu::CommandRecorder& recorder, gpu::GpuTimer& timer, StrokeRenderer& renderer,
                  const QuadBatch& batch, glm::vec3 canvas, bool liveColour, FrameResult& result) {
    renderer.setQuads(batch);
    VkCommandBuffer cmd = recorder.begin();
    timer.reset(cmd);
    renderer.record(cmd, timer, canvas, 0, liveColour);
    renderer.recordReadback(cmd, timer);
    recorder.submitAndWait("painting");
    collectGpuTimes(timer, result);
    result.fragments = renderer.fragmentInvocations();
    auto t0 = FrameClock::now();
    result.painting = renderer.readback();
    result.stagesMs["readback"] += msSince(t0);
}

double rawDrawMs(gpu::CommandRecorder& recorder, gpu::GpuTimer& timer, StrokeRenderer& renderer, glm::vec3 canvas) {
    VkCommandBuffer cmd = recorder.begin();
    timer.reset(cmd);
    renderer.recordRaw(cmd, timer, canvas);
    recorder.submitAndWait("raw draw");
    double ms = 0;
    for (auto& [pass, passMs] : timer.results())
        if (pass == "raw_draw") ms += passMs;
    return ms;
}

}  // namespace impasto
