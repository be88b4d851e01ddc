// What the CPU the process runs on can do, for the hand-vectorised kernels that have a portable twin, and
// the one hint to it that the code gives by hand.
#pragma once

namespace impasto {

// Starts loading the cache line at p. An asm statement, which the compiler keeps: GCC 12 takes a function
// made of __builtin_prefetch calls alone for one without side effects and drops the calls to it.
inline void prefetchLine(const void* p) {
#if defined(__x86_64__) || defined(__i386__)
    asm volatile("prefetcht0 %0" : : "m"(*static_cast<const char*>(p)));
#else
    __builtin_prefetch(p);
#endif
}

// Whether the CPU has AVX2, found out once; a kernel's AVX2 and portable paths give the same bits.
inline bool hasAvx2() {
    static const bool avx2 = (__builtin_cpu_init(), __builtin_cpu_supports("avx2"));
    return avx2;
}

}  // namespace impasto
