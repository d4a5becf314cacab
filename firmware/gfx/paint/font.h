#pragma once
/// \file
/// A built-in 5x7 bitmap font (digits, A-Z, a-z and a few symbols) for marker
/// labels; no font files on the device. Characters without a glyph are drawn
/// as '?'.

#include <string_view>

#include "marq/gfx/canvas.h"
#include "marq/gfx/framebuffer.h"

namespace marq::gfx::font {

constexpr int kGlyphWidth = 5;
constexpr int kGlyphHeight = 7;
/// Glyph width plus one column of spacing.
constexpr int kAdvance = kGlyphWidth + 1;

bool hasGlyph(char c);
/// Whether pixel (column, row) of c's glyph is set; false outside the 5x7 cell.
bool glyphPixel(char c, int column, int row);

/// Width in pixels of text at this scale, without the spacing after the last
/// character.
int textWidth(std::string_view text, int scale);
inline int textHeight(int scale) { return kGlyphHeight * scale; }

/// Draws text with its top-left corner at (x, y), each font pixel a
/// scale x scale block, clipped to the framebuffer. Does not allocate.
void drawText(const FramebufferView& fb, int x, int y, std::string_view text, Xrgb color,
              int scale);
void drawText(Canvas& canvas, int x, int y, std::string_view text, Xrgb color, int scale);

}  // namespace marq::gfx::font
