#pragma once
/// \file
/// The default 3D content until a scene file is loaded: a lit, textured cube
/// standing on every posed marker, one edge long, tinted by the marker id.

#include <span>

#include "marq/base/detection.h"
#include "marq/gfx/draw_list.h"

namespace marq::gfx {

class MarkerScene {
public:
    /// Up to `capacity` cubes per frame (reserved once).
    MarkerScene(double markerSizeM, std::size_t capacity = 64);

    /// Replaces list.items by one cube per posed detection. Does not
    /// allocate.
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

}  // namespace marq::gfx
