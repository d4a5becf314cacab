#pragma once
/// \file
/// Fixed-point numbers with the format in the type: Fixed<F> holds value *
/// 2^F in an integer of type Rep. The rasterizer's per-pixel work uses only
/// these, so boards without fast floating point draw the same pictures.

#include <cmath>
#include <cstdint>

namespace marq::gfx::raster {

template <int FractionBits, typename Rep = std::int32_t>
struct Fixed {
    static constexpr int kFractionBits = FractionBits;
    static constexpr Rep kOne = Rep{1} << FractionBits;

    Rep raw = 0;

    static constexpr Fixed fromRaw(Rep raw) { return Fixed{raw}; }
    static constexpr Fixed fromInt(int value) { return Fixed{static_cast<Rep>(value) * kOne}; }
    /// Rounds to the nearest representable value.
    static Fixed fromFloat(double value) {
        return Fixed{static_cast<Rep>(std::llround(value * static_cast<double>(kOne)))};
    }

    constexpr double toDouble() const {
        return static_cast<double>(raw) / static_cast<double>(kOne);
    }

    friend constexpr Fixed operator+(Fixed a, Fixed b) { return Fixed{a.raw + b.raw}; }
    friend constexpr Fixed operator-(Fixed a, Fixed b) { return Fixed{a.raw - b.raw}; }
    friend constexpr bool operator==(Fixed a, Fixed b) { return a.raw == b.raw; }
    friend constexpr auto operator<=>(Fixed a, Fixed b) { return a.raw <=> b.raw; }
};

/// Window coordinates: 1/16 pixel (the sub-pixel precision of most GPUs).
using Q4 = Fixed<4>;
/// Unit-range attributes: colour channels and texture coordinates.
using Q12 = Fixed<12>;
/// Eye-space distance w in metres (up to 32 km).
using Q16 = Fixed<16>;
/// Window depth in [0,1], the z-buffer's format.
using Q24 = Fixed<24>;

}  // namespace marq::gfx::raster
