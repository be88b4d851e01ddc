// What the CPU the process runs on can do, for the hand-vectorised kernels that have a portable twin.
#pragma once

namespace impasto {

// Whether the CPU has AVX2, found out once; a kernel's AVX2 and portable paths give the same bits.
inline bool hasAvx2() {
    static const bool avx2 = (__builtin_cpu_init(), __builtin_cpu_supports("avx2"));
    return avx2;
}

}  // namespace impasto
