#pragma once
/// \file
/// The 8-bit arithmetic of the widget layer, shared by every drawing call
/// and the software blend (the GL blend computes the same in float).

#include <cstdint>

#include "marq/gfx/canvas.h"

namespace marq::gfx::pixel {

/// a * b / 255, rounded to nearest, exact for 0..255 inputs.
constexpr std::uint32_t mul255(std::uint32_t a, std::uint32_t b) {
    const std::uint32_t t = a * b + 128U;
    return (t + (t >> 8)) >> 8;
}

/// Straight ARGB to premultiplied.
constexpr std::uint32_t premultiply(Argb32 color) {
    const std::uint32_t a = color >> 24;
    if (a == 255) return color;
    return (a << 24) | (mul255((color >> 16) & 0xFFU, a) << 16) |
           (mul255((color >> 8) & 0xFFU, a) << 8) | mul255(color & 0xFFU, a);
}

static_assert(mul255(255, 255) == 255 && mul255(128, 255) == 128 && mul255(1, 127) == 0 &&
              mul255(1, 128) == 1);

}  // namespace marq::gfx::pixel
