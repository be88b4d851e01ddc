// int(std::floor(v)) and int(std::ceil(v)) for finite |v| < 2^31, without the rounding sequences
// that SSE2 needs for them (roundss is SSE4.1): a conversion, a compare and an add. float() of the
// result is std::floor(v) (or std::ceil(v)) exactly wherever that fits in an int.
#pragma once

namespace impasto {

inline int floorToInt(float v) {
    const int i = int(v);
    return i - int(float(i) > v);
}

inline int ceilToInt(float v) {
    const int i = int(v);
    return i + int(float(i) < v);
}

}  // namespace impasto
