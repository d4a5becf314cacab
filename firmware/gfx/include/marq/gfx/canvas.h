#pragma once
/// \file
/// The one 2D primitive every backend offers: an axis-aligned solid
/// rectangle. Lines, dots, text and widgets are made of rectangles on the
/// CPU, so the software and GL backends put the overlay on the same pixels.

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

}  // namespace marq::gfx
