#pragma once
/// \file
/// Clipped drawing primitives on an XRGB framebuffer. Every function accepts
/// coordinates anywhere (far outside the picture, NaN, infinity) and only ever
/// writes pixels inside [0,width) x [0,height); none allocates.

#include "marq/base/geometry.h"
#include "marq/gfx/canvas.h"
#include "marq/gfx/framebuffer.h"

namespace marq::gfx::raster {

/// Sets one pixel if it lies inside the framebuffer.
void plot(const FramebufferView& fb, int x, int y, Xrgb color);

/// Fills the rectangle [x, x+w) x [y, y+h), clipped.
void fillRect(const FramebufferView& fb, int x, int y, int w, int h, Xrgb color);

/// A filled size x size square whose centre pixel is `centre` rounded to the
/// nearest pixel (for even sizes the extra row/column is below/right).
void fillSquare(const FramebufferView& fb, const Vec2& centre, int size, Xrgb color);

/// A line from a to b (pixel centres at integer coordinates), clipped to the
/// framebuffer. thickness 1..3 pixels (values outside are clamped), measured
/// across the line's major axis.
void drawLine(const FramebufferView& fb, const Vec2& a, const Vec2& b, Xrgb color,
              int thickness = 1);

/// Lines between consecutive points and from the last back to the first.
void drawClosedPolygon(const FramebufferView& fb, const Vec2* points, int count, Xrgb color,
                       int thickness = 1);

/// The same drawing on any canvas (the GL backend batches the rectangles).
void fillSquare(Canvas& canvas, const Vec2& centre, int size, Xrgb color);
void drawLine(Canvas& canvas, const Vec2& a, const Vec2& b, Xrgb color, int thickness = 1);
void drawClosedPolygon(Canvas& canvas, const Vec2* points, int count, Xrgb color,
                       int thickness = 1);

}  // namespace marq::gfx::raster
