// int(std::floor(v)) and int(std::ceil(v)) for finite |v| < 2^31, without the rounding sequences
// that SSE2 needs for them (roundss is SSE4.1): a conversion, a compare and an add. float() of the
// result is std::floor(v) (or std::ceil(v)) exactly wherever that fits in an int.
#pragma once

#include <cstdint>

namespace impasto {

// std::lround(v) for 0 <= v < 2^32, inline where lround is a call into the maths library (it may set
// errno): v + 1/2 is exact in a double, so truncating it rounds halves up as lround does.
inline uint32_t roundToUint(float v) { return uint32_t(double(v) + 0.5); }

inline int floorToInt(float v) {
    const int i = int(v);
    return i - int(float(i) > v);
}

inline int ceilToInt(float v) {
    const int i = int(v);
    return i + int(float(i) < v);
}

}  // namespace impasto
