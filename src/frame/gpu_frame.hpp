// What both styles do the same way around the GPU: file the timed passes under the DESIGN.md
// stages, and paint a quad batch and read the canvas back.
#pragma once

#include <chrono>

#include <glm/vec3.hpp>

#include "frame/frame_result.hpp"
#include "gpu/commands.hpp"
#include "gpu/timestamps.hpp"
#include "paint/stroke_quads.hpp"
#include "paint/stroke_renderer.hpp"

namespace impasto {

using FrameClock = std::chrono::steady_clock;

inline double msBetween(FrameClock::time_point from, FrameClock::time_point to) {
    return std::chrono::duration<double, std::milli>(to - from).count();
}

inline double msSince(FrameClock::time_point t0) { return msBetween(t0, FrameClock::now()); }

// Adds the timer's passes of the last submission to result.passesMs, and to the stages: the stroke
// pass to Stage::Painting, the copies to the host to Stage::Readback, every other pass to
// Stage::TensorField.
void collectGpuTimes(const gpu::GpuTimer& timer, FrameResult& result);

// Draws the batch over the canvas colour and copies the canvas for the host, without waiting.
void submitPainting(gpu::CommandRecorder& recorder, gpu::GpuTimer& timer, StrokeRenderer& renderer,
                    const QuadBatch& batch, glm::vec3 canvas, bool liveColour);
// Waits for that submission and reads the painting, its passes' times and fragment count into result.
void readPainting(gpu::CommandRecorder& recorder, const gpu::GpuTimer& timer, const StrokeRenderer& renderer,
                  FrameResult& result);
// Both, one after the other.
void paintAndRead(gpu::CommandRecorder& recorder, gpu::GpuTimer& timer, StrokeRenderer& renderer,
                  const QuadBatch& batch, glm::vec3 canvas, bool liveColour, FrameResult& result);

// The driver's own limit: draws the quads the renderer already holds (from its last
// setQuads) with the flat pipeline, waits, and returns the GPU milliseconds of the "raw_draw" pass.
// The count of fragments it shaded is then renderer.rawFragmentInvocations().
double rawDrawMs(gpu::CommandRecorder& recorder, gpu::GpuTimer& timer, StrokeRenderer& renderer, glm::vec3 canvas);
// Either diagnostic draw of those quads (StrokeRenderer::recordDiagnostic), in GPU milliseconds.
double diagnosticDrawMs(gpu::CommandRecorder& recorder, gpu::GpuTimer& timer, StrokeRenderer& renderer,
                        glm::vec3 canvas, DiagnosticDraw draw);

}  // namespace impasto
