#pragma once
/// \file
/// The default content for tracked markers, turned by the frame loop into
/// what a compositor draws (the compositor itself knows nothing of
/// markers):
/// - MarkerScene: a lit, textured cube standing on every posed marker, one
///   marker edge long, tinted by the id, as a DrawList for drawMeshes();
/// - drawMarkerOverlay(): outline, corner dots (corner 0 in its own colour,
///   so orientation shows) and the id label, as rectangles on a Canvas (a
///   RectList for drawRects()).
/// Both only read the detections; neither allocates per frame.

#include <cstddef>
#include <span>

#include "marq/base/detection.h"
#include "marq/gfx/canvas.h"
#include "marq/gfx/draw_list.h"

namespace marq::gfx {

class MarkerScene {
public:
    /// Up to `capacity` cubes per frame (reserved once).
    explicit MarkerScene(double markerSizeM, std::size_t capacity = 64);

    /// Replaces list.items by one cube per posed detection and sets the
    /// light. Does not allocate once `list` holds `capacity` items (the
    /// first call reserves them). The items borrow this object's cube and
    /// texture.
    void build(std::span<const Detection> detections, DrawList& list) const;

    const Mesh& cube() const { return cube_; }
    const Texture& texture() const { return texture_; }
    std::size_t capacity() const { return capacity_; }

private:
    double markerSizeM_;
    std::size_t capacity_;
    Mesh cube_;
    Texture texture_;
};

/// Colours of the overlay, public so tests and other content agree on them.
namespace palette {
constexpr Xrgb kOutline = rgb(0x00, 0xFF, 0x00);
constexpr Xrgb kCorner = rgb(0xFF, 0x00, 0x00);
constexpr Xrgb kFirstCorner = rgb(0xFF, 0x00, 0xFF);  ///< corner 0, bottom-left
constexpr Xrgb kLabel = rgb(0xFF, 0xFF, 0xFF);
constexpr Xrgb kLabelShadow = rgb(0x00, 0x00, 0x00);
}  // namespace palette

constexpr int kLineThickness = 2;
constexpr int kCornerDotSize = 5;

/// The marker overlay of `detections` onto `canvas`, marker by marker.
/// Does not allocate (a RectList past its capacity grows once).
void drawMarkerOverlay(Canvas& canvas, std::span<const Detection> detections);

}  // namespace marq::gfx
