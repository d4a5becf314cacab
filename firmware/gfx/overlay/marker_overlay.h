#pragma once
/// \file
/// The 2D marker overlay every backend draws: outline, corner dots (corner 0
/// in its own colour, so orientation shows) and the id label.

#include <span>

#include "marq/base/detection.h"
#include "marq/gfx/canvas.h"

namespace marq::gfx {

/// Colours of the drawing, public so tests and other backends agree on them.
namespace palette {
constexpr Xrgb kOutline = rgb(0x00, 0xFF, 0x00);
constexpr Xrgb kCorner = rgb(0xFF, 0x00, 0x00);
constexpr Xrgb kFirstCorner = rgb(0xFF, 0x00, 0xFF);  ///< corner 0, bottom-left
constexpr Xrgb kLabel = rgb(0xFF, 0xFF, 0xFF);
constexpr Xrgb kLabelShadow = rgb(0x00, 0x00, 0x00);
}  // namespace palette

constexpr int kLineThickness = 2;
constexpr int kCornerDotSize = 5;

/// Does not allocate.
void drawMarkerOverlay(Canvas& canvas, std::span<const Detection> detections);

}  // namespace marq::gfx
