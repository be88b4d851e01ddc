// Which side does a piece of work that either can (ComputeSide) on this device.
#pragma once

#include "base/params.hpp"
#include "gpu/context.hpp"

namespace impasto {

// On a GPU the CPU stages set the frame rate, and what the GPU can take from them it does. On a CPU
// driver the GPU's work runs on the cores the CPU stages need, and a triangle costs it far more than
// it costs a GPU, so there the CPU keeps the work.
inline bool onGpu(const gpu::Context& ctx, ComputeSide side) {
    return side == ComputeSide::Gpu ||
           (side == ComputeSide::Auto && ctx.properties().deviceType != VK_PHYSICAL_DEVICE_TYPE_CPU);
}

}  // namespace impasto
