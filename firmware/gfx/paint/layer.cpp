#include <algorithm>
#include <atomic>
#include <cmath>

#include "marq/gfx/canvas.h"
#include "paint/pixel_math.h"

namespace marq::gfx {
namespace {

std::atomic<std::uint64_t> nextGeneration{1};

}  // namespace

Rect Rect::intersected(const Rect& o) const {
    const int x0 = std::max(x, o.x);
    const int y0 = std::max(y, o.y);
    const int x1 = std::min(right(), o.right());
    const int y1 = std::min(bottom(), o.bottom());
    if (x1 <= x0 || y1 <= y0) return {};
    return {x0, y0, x1 - x0, y1 - y0};
}

Rect Rect::united(const Rect& o) const {
    if (empty()) return o;
    if (o.empty()) return *this;
    const int x0 = std::min(x, o.x);
    const int y0 = std::min(y, o.y);
    return {x0, y0, std::max(right(), o.right()) - x0, std::max(bottom(), o.bottom()) - y0};
}

Layer::Layer(int width, int height)
    : width_(width),
      height_(height),
      clip_{0, 0, width, height},
      pixels_(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0U),
      rows_(static_cast<std::size_t>(height)),
      generation_(nextGeneration.fetch_add(1)) {
    // Everything counts as changed at first, so a GL backend uploads the
    // whole (transparent) layer once.
    changed_ = {0, 0, width, height};
}

void Layer::setClip(const Rect& clip) { clip_ = clip.intersected({0, 0, width_, height_}); }

void Layer::touched(const Rect& area) {
    changed_ = changed_.united(area);
    for (int y = area.y; y < area.bottom(); ++y) {
        RowSpan& span = rows_[static_cast<std::size_t>(y)];
        if (span.begin >= span.end) {
            span = {area.x, area.right()};
        } else {
            span.begin = std::min(span.begin, area.x);
            span.end = std::max(span.end, area.right());
        }
    }
}

void Layer::blendPixel(std::uint32_t& dst, std::uint32_t src) {
    const std::uint32_t inverse = 255U - (src >> 24);
    if (inverse == 0) {
        dst = src;
        return;
    }
    std::uint32_t out = 0;
    for (int shift = 0; shift < 32; shift += 8) {
        const std::uint32_t s = (src >> shift) & 0xFFU;
        const std::uint32_t d = (dst >> shift) & 0xFFU;
        out |= (s + pixel::mul255(d, inverse)) << shift;
    }
    dst = out;
}

void Layer::clear(const Rect& rect) {
    const Rect area = rect.intersected(clip_);
    if (area.empty()) return;
    changed_ = changed_.united(area);
    for (int y = area.y; y < area.bottom(); ++y) {
        std::uint32_t* row =
            &pixels_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_)];
        std::fill(row + area.x, row + area.right(), 0U);
        // Shrink the row's ink span to what is left, so the compositors
        // do not keep blending pixels that are transparent now.
        RowSpan& span = rows_[static_cast<std::size_t>(y)];
        int begin = span.begin;
        int end = span.end;
        while (begin < end && row[begin] == 0) ++begin;
        while (end > begin && row[end - 1] == 0) --end;
        span = begin < end ? RowSpan{begin, end} : RowSpan{};
    }
}

void Layer::fillRect(const Rect& rect, Argb32 color) {
    const Rect area = rect.intersected(clip_);
    const std::uint32_t src = pixel::premultiply(color);
    if (area.empty() || src == 0) return;
    for (int y = area.y; y < area.bottom(); ++y) {
        std::uint32_t* row =
            &pixels_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_)];
        for (int x = area.x; x < area.right(); ++x) blendPixel(row[x], src);
    }
    touched(area);
}

void Layer::strokeRect(const Rect& rect, int thickness, Argb32 color) {
    if (rect.empty() || thickness <= 0) return;
    const int t = std::min({thickness, (rect.w + 1) / 2, (rect.h + 1) / 2});
    fillRect({rect.x, rect.y, rect.w, t}, color);
    fillRect({rect.x, rect.bottom() - t, rect.w, t}, color);
    fillRect({rect.x, rect.y + t, t, rect.h - 2 * t}, color);
    fillRect({rect.right() - t, rect.y + t, t, rect.h - 2 * t}, color);
}

void Layer::blendCoverage(int x, int y, const std::uint8_t* coverage, int w, int h, int stride,
                          Argb32 color) {
    const Rect area = Rect{x, y, w, h}.intersected(clip_);
    if (area.empty()) return;
    const std::uint32_t alpha = color >> 24;
    for (int py = area.y; py < area.bottom(); ++py) {
        const std::uint8_t* src = coverage + static_cast<std::ptrdiff_t>(py - y) * stride - x;
        std::uint32_t* row =
            &pixels_[static_cast<std::size_t>(py) * static_cast<std::size_t>(width_)];
        for (int px = area.x; px < area.right(); ++px) {
            if (src[px] == 0) continue;
            const std::uint32_t a = pixel::mul255(src[px], alpha);
            blendPixel(row[px], pixel::premultiply((color & 0x00FFFFFFU) | (a << 24)));
        }
    }
    touched(area);
}

void Layer::blendPremultiplied(int x, int y, const std::uint32_t* pixels, int w, int h,
                               int stride) {
    const Rect area = Rect{x, y, w, h}.intersected(clip_);
    if (area.empty()) return;
    for (int py = area.y; py < area.bottom(); ++py) {
        const std::uint32_t* src = pixels + static_cast<std::ptrdiff_t>(py - y) * stride - x;
        std::uint32_t* row =
            &pixels_[static_cast<std::size_t>(py) * static_cast<std::size_t>(width_)];
        for (int px = area.x; px < area.right(); ++px) {
            if (src[px] != 0) blendPixel(row[px], src[px]);
        }
    }
    touched(area);
}

void Layer::fillDisc(float cx, float cy, float radius, Argb32 color) {
    if (!(radius > 0) || !std::isfinite(cx) || !std::isfinite(cy)) return;
    const Rect box{static_cast<int>(std::floor(cx - radius - 1)),
                   static_cast<int>(std::floor(cy - radius - 1)),
                   static_cast<int>(std::ceil(2 * radius + 3)),
                   static_cast<int>(std::ceil(2 * radius + 3))};
    const Rect area = box.intersected(clip_);
    if (area.empty()) return;
    const std::uint32_t alpha = color >> 24;
    for (int py = area.y; py < area.bottom(); ++py) {
        std::uint32_t* row =
            &pixels_[static_cast<std::size_t>(py) * static_cast<std::size_t>(width_)];
        const float dy = static_cast<float>(py) + 0.5F - cy;
        for (int px = area.x; px < area.right(); ++px) {
            const float dx = static_cast<float>(px) + 0.5F - cx;
            // Coverage ramps over one pixel across the circle.
            const float c = std::clamp(radius + 0.5F - std::sqrt(dx * dx + dy * dy), 0.0F, 1.0F);
            if (c <= 0) continue;
            const auto a =
                pixel::mul255(static_cast<std::uint32_t>(std::lround(c * 255.0F)), alpha);
            blendPixel(row[px], pixel::premultiply((color & 0x00FFFFFFU) | (a << 24)));
        }
    }
    touched(area);
}

LayerView Layer::takeView() {
    LayerView view{pixels_.data(), width_, height_, width_, rows_, changed_, generation_};
    changed_ = {};
    return view;
}

void blendLayer(const FramebufferView& target, const LayerView& layer) {
    const int height = std::min(target.height, layer.height);
    const int width = std::min(target.width, layer.width);
    for (int y = 0; y < height; ++y) {
        const RowSpan span = layer.rows[static_cast<std::size_t>(y)];
        const int end = std::min(span.end, width);
        const std::uint32_t* src =
            layer.pixels + static_cast<std::ptrdiff_t>(y) * layer.stridePixels;
        Xrgb* dst = &target.at(0, y);
        for (int x = std::max(span.begin, 0); x < end; ++x) {
            const std::uint32_t s = src[x];
            if (s == 0) continue;
            const std::uint32_t inverse = 255U - (s >> 24);
            Xrgb out = 0;
            for (int shift = 0; shift < 24; shift += 8) {
                const std::uint32_t c =
                    ((s >> shift) & 0xFFU) + pixel::mul255((dst[x] >> shift) & 0xFFU, inverse);
                out |= c << shift;
            }
            dst[x] = out;
        }
    }
}

}  // namespace marq::gfx
