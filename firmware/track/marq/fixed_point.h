#pragma once
// Private to the tracking room: integer helpers of the marq tracker's hot
// path. Fixed-point values carry their format in the type name (QN: N
// fractional bits), so the translation units that use them hold no floating
// point at all (checked by compiling them with -mgeneral-regs-only).

#include <cstdint>

namespace marq::track::fixed {

constexpr int kOne = 256;  ///< 1.0 in Q8

/// A pixel position with 8 fractional bits (1/256 px), marq's pixel convention.
struct PointQ8 {
    std::int32_t x = 0;
    std::int32_t y = 0;
};

/// Floor of the square root.
constexpr std::uint64_t isqrt(std::uint64_t value) {
    if (value < 2) return value;
    std::uint64_t root = 0;
    std::uint64_t bit = std::uint64_t{1} << 62;
    while (bit > value) bit >>= 2;
    while (bit != 0) {
        if (value >= root + bit) {
            value -= root + bit;
            root = (root >> 1) + bit;
        } else {
            root >>= 1;
        }
        bit >>= 2;
    }
    return root;
}

/// Set bits of a 64-bit word without relying on a popcount instruction (the
/// fixed-point build has no SIMD registers to borrow one from).
constexpr int popcount64(std::uint64_t v) {
    v = v - ((v >> 1) & 0x5555555555555555ULL);
    v = (v & 0x3333333333333333ULL) + ((v >> 2) & 0x3333333333333333ULL);
    v = (v + (v >> 4)) & 0x0f0f0f0f0f0f0f0fULL;
    return static_cast<int>((v * 0x0101010101010101ULL) >> 56);
}

/// Rounded division for signed 64-bit integers (denominator non-zero).
constexpr std::int64_t divRound(std::int64_t num, std::int64_t den) {
    if (den < 0) {
        num = -num;
        den = -den;
    }
    return num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den);
}

/// The z component of the cross product of (ax, ay) and (bx, by).
constexpr std::int64_t cross(std::int64_t ax, std::int64_t ay, std::int64_t bx, std::int64_t by) {
    return ax * by - ay * bx;
}

/// Bits needed to hold |v|.
constexpr int bitWidth(std::uint64_t v) {
    int bits = 0;
    while (v != 0) {
        v >>= 1;
        ++bits;
    }
    return bits;
}

}  // namespace marq::track::fixed
