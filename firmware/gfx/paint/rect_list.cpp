#include <algorithm>
#include <cstdint>

#include "marq/gfx/canvas.h"

namespace marq::gfx {

RectList::RectList(int width, int height, std::size_t capacity) : width_(width), height_(height) {
    rects_.reserve(capacity);
}

void RectList::reset(int width, int height) {
    width_ = width;
    height_ = height;
    rects_.clear();
}

void RectList::fillRect(int x, int y, int w, int h, Xrgb color) {
    if (w <= 0 || h <= 0) return;
    // 64-bit so that x + w cannot overflow for extreme inputs.
    const auto x0 = std::max<std::int64_t>(x, 0);
    const auto y0 = std::max<std::int64_t>(y, 0);
    const auto x1 = std::min<std::int64_t>(std::int64_t{x} + w, width_);
    const auto y1 = std::min<std::int64_t>(std::int64_t{y} + h, height_);
    if (x0 >= x1 || y0 >= y1) return;
    rects_.push_back({static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1 - x0),
                      static_cast<int>(y1 - y0), color});
}

}  // namespace marq::gfx
