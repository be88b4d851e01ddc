#include "edge/environment.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "base/error.hpp"

namespace impasto {
namespace {

const char* variable(const char* name) {
    const char* v = std::getenv(name);
    return v && *v ? v : nullptr;
}

uint64_t positiveNumber(const char* name, const char* value, const char* unit) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(value, &end, 10);
    if (*end != '\0' || v == 0 || value[0] == '-')
        throw Error(std::string(name) + "='" + value + "' is not a number of " + unit + " > 0");
    return uint64_t(v);
}

}  // namespace

gpu::ContextOptions contextOptionsFromEnvironment(const std::string& device) {
    gpu::ContextOptions o;
    const char* validation = variable("IMPASTO_VALIDATION");
    o.validation = validation && std::strcmp(validation, "0") != 0;
    o.device = device;
    if (o.device.empty())
        if (const char* v = variable("IMPASTO_DEVICE")) o.device = v;
    if (const char* v = variable("IMPASTO_GPU_MEMORY_BUDGET_MB"))
        o.memoryBudgetBytes = positiveNumber("IMPASTO_GPU_MEMORY_BUDGET_MB", v, "MiB") << 20;
    if (const char* v = variable("IMPASTO_FAULT_DEVICE_LOST_AT"))
        o.deviceLostAtSubmission = positiveNumber("IMPASTO_FAULT_DEVICE_LOST_AT", v, "submissions");
    return o;
}

size_t cpuThreadsFromEnvironment() {
    const char* v = variable("IMPASTO_CPU_THREADS");
    return v ? size_t(std::min<uint64_t>(positiveNumber("IMPASTO_CPU_THREADS", v, "threads"), 64)) : 0;
}

}  // namespace impasto
