#pragma once
// Private to the tracking room: reading grey levels of a LumaView in the
// marq detector's stages, integer only.

#include <cstddef>
#include <cstdint>

#include "fixed_point.h"
#include "marq/track/luma_view.h"

namespace marq::track {

inline int lumaAt(const LumaView& view, int x, int y) {
    return view.pixels[static_cast<std::ptrdiff_t>(y) * view.stride +
                       static_cast<std::ptrdiff_t>(x) * view.pixelStep];
}

/// Bilinear grey level (Q8) at a Q8 position; -1 outside the picture.
inline int bilinearQ8(const LumaView& view, std::int32_t xQ8, std::int32_t yQ8) {
    constexpr int kOne = fixed::kOne;
    if (xQ8 < 0 || yQ8 < 0) return -1;
    const int x0 = xQ8 >> 8, y0 = yQ8 >> 8;
    if (x0 >= view.width - 1 || y0 >= view.height - 1) return -1;
    const int fx = xQ8 & 255, fy = yQ8 & 255;
    const std::uint8_t* p = view.pixels + static_cast<std::ptrdiff_t>(y0) * view.stride +
                            static_cast<std::ptrdiff_t>(x0) * view.pixelStep;
    const int top = p[0] * (kOne - fx) + p[view.pixelStep] * fx;
    const int bottom = p[view.stride] * (kOne - fx) + p[view.stride + view.pixelStep] * fx;
    return (top * (kOne - fy) + bottom * fy) >> 8;
}

}  // namespace marq::track
