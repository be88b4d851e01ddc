// The environment of the impasto command and of the plugins, read once at their edge: the library
// itself reads none.
//   IMPASTO_VALIDATION=1            Khronos validation and synchronization validation
//   IMPASTO_DEVICE=NAME             the device when --device is not given
//   IMPASTO_GPU_MEMORY_BUDGET_MB=N  allocations beyond N MiB fail as the driver's out-of-memory does
//   IMPASTO_FAULT_DEVICE_LOST_AT=N  the N-th queue submission on fails as after a device loss
//   IMPASTO_CPU_THREADS=N           the CPU stages' threads (1: all on the calling thread)
#pragma once

#include <string>

#include "gpu/context.hpp"

namespace impasto {

// `device` (the --device option) wins over IMPASTO_DEVICE. A malformed number is an Error naming the
// variable.
gpu::ContextOptions contextOptionsFromEnvironment(const std::string& device);

// IMPASTO_CPU_THREADS, or 0 (the cores, at most 8) when it is not set.
size_t cpuThreadsFromEnvironment();

}  // namespace impasto
