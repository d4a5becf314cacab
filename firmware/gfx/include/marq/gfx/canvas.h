#pragma once
/// \file
/// 2D drawing surfaces.
/// - Canvas: the 2D primitives' one operation, an axis-aligned solid
///   rectangle; RectList records them for Compositor::drawRects (software:
///   into memory, GL: one batched draw), so every backend puts them on the
///   same pixels.
/// - Layer: the widget layer (docs/widgets.md). Widgets draw on the CPU into
///   premultiplied ARGB pixels; every backend blends the layer over video
///   and 3D with the same source-over rule, so software and GL agree.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "marq/gfx/framebuffer.h"

namespace marq::gfx {

class Canvas {
public:
    virtual ~Canvas() = default;
    virtual int width() const = 0;
    virtual int height() const = 0;
    /// Fills [x, x+w) x [y, y+h), clipped to the canvas; w or h <= 0 draws
    /// nothing.
    virtual void fillRect(int x, int y, int w, int h, Xrgb color) = 0;
};

/// Draws straight into pixel memory.
class FramebufferCanvas final : public Canvas {
public:
    explicit FramebufferCanvas(const FramebufferView& target) : target_(target) {}
    int width() const override { return target_.width; }
    int height() const override { return target_.height; }
    void fillRect(int x, int y, int w, int h, Xrgb color) override;
    void retarget(const FramebufferView& target) { target_ = target; }

private:
    FramebufferView target_;
};

/// One rectangle of a RectList, clipped to the list's canvas (never empty).
struct SolidRect {
    int x = 0, y = 0, w = 0, h = 0;
    Xrgb color = 0;
};

/// A 2D layer of opaque solid rectangles: what drawMarkerOverlay() and the
/// raster and font primitives draw on it, recorded in order and handed to
/// Compositor::drawRects(), which puts them straight onto the picture, later
/// ones over earlier ones (no blending), so every backend writes the same
/// pixels. Each rectangle is clipped to width x height as it is recorded.
/// reset() keeps the capacity: nothing allocates once a frame's rectangles
/// have fit (a marker outline is about 4 x its edge in pixels, a label
/// about 20 per character).
class RectList final : public Canvas {
public:
    /// Rectangles reserved at construction: room for a dozen labelled
    /// markers of 100 px before the list grows.
    static constexpr std::size_t kDefaultCapacity = 8192;

    explicit RectList(int width = 0, int height = 0, std::size_t capacity = kDefaultCapacity);

    /// Empties the list for a picture of width x height; keeps the capacity.
    void reset(int width, int height);
    int width() const override { return width_; }
    int height() const override { return height_; }
    void fillRect(int x, int y, int w, int h, Xrgb color) override;

    std::span<const SolidRect> rects() const { return rects_; }

private:
    int width_, height_;
    std::vector<SolidRect> rects_;
};

/// Half-open pixel rectangle [x, x+w) x [y, y+h).
struct Rect {
    int x = 0, y = 0, w = 0, h = 0;

    bool empty() const { return w <= 0 || h <= 0; }
    int right() const { return x + w; }
    int bottom() const { return y + h; }
    Rect intersected(const Rect& o) const;
    /// The bounding box of both; an empty rectangle does not count.
    Rect united(const Rect& o) const;
    bool intersects(const Rect& o) const { return !intersected(o).empty(); }
    bool operator==(const Rect&) const = default;
};

/// 0xAARRGGBB with straight (not premultiplied) alpha: what UI files and
/// widgets speak.
using Argb32 = std::uint32_t;
constexpr Argb32 argb(std::uint8_t a, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    return (Argb32{a} << 24) | (Argb32{r} << 16) | (Argb32{g} << 8) | Argb32{b};
}

/// Where a layer row has ink: pixels outside [begin, end) are transparent.
struct RowSpan {
    std::int32_t begin = 0, end = 0;
};

/// What a compositor blends: premultiplied 0xAARRGGBB pixels (row-major,
/// the picture's size), the ink span of every row, and the rectangle that
/// changed since the previous frame's view (a GL backend re-uploads only
/// that; `generation` tells a new layer from the same one redrawn).
struct LayerView {
    const std::uint32_t* pixels = nullptr;
    int width = 0;
    int height = 0;
    int stridePixels = 0;
    std::span<const RowSpan> rows;
    Rect changed;
    std::uint64_t generation = 0;  ///< unique per Layer object
};

/// The widget layer's pixels. Every drawing call is clipped to clip() and
/// blends source-over in premultiplied alpha; nothing allocates after
/// construction.
class Layer {
public:
    Layer(int width, int height);

    int width() const { return width_; }
    int height() const { return height_; }

    void setClip(const Rect& clip);
    void resetClip() { setClip({0, 0, width_, height_}); }
    const Rect& clip() const { return clip_; }

    /// Makes the rectangle (within the clip) transparent.
    void clear(const Rect& rect);
    void fillRect(const Rect& rect, Argb32 color);
    /// 8-bit coverage (glyphs, anti-aliased shapes) times `color` at (x, y).
    void blendCoverage(int x, int y, const std::uint8_t* coverage, int w, int h, int stride,
                       Argb32 color);
    /// Blends premultiplied pixels (an image) with its top-left at (x, y).
    void blendPremultiplied(int x, int y, const std::uint32_t* pixels, int w, int h, int stride);
    /// An anti-aliased disc; coverage from the distance to the circle.
    void fillDisc(float cx, float cy, float radius, Argb32 color);
    /// A rectangle's outline `thickness` pixels wide, inside the rectangle.
    void strokeRect(const Rect& rect, int thickness, Argb32 color);

    std::uint32_t pixel(int x, int y) const {
        return pixels_[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                       static_cast<std::size_t>(x)];
    }

    /// The view for this frame; the changed rectangle restarts empty.
    LayerView takeView();

private:
    void blendPixel(std::uint32_t& dst, std::uint32_t src);
    void touched(const Rect& area);

    int width_, height_;
    Rect clip_;
    std::vector<std::uint32_t> pixels_;
    std::vector<RowSpan> rows_;
    Rect changed_;
    std::uint64_t generation_;
};

/// Blends a layer's ink spans over the picture with the same arithmetic the
/// GL backend's blending does: out = src + dst * (255 - a) / 255, rounded.
void blendLayer(const FramebufferView& target, const LayerView& layer);

}  // namespace marq::gfx
