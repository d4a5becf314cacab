#pragma once
/// \file
/// The software rasterizer's core (as the thesis' Klimt): scanline triangles
/// with a z-buffer, Gouraud colours, nearest-texel texturing and alpha
/// blending, all perspective-correct. Coverage follows the top-left rule at
/// pixel centres (x + 0.5, y + 0.5), as OpenGL does, so neighbouring
/// triangles neither overlap nor leave gaps and the GL backend draws the
/// same pixels. Setup is per triangle in double; every per-pixel step is
/// integer (Fixed formats below).

#include <array>
#include <cstdint>
#include <vector>

#include "marq/gfx/draw_list.h"
#include "marq/gfx/framebuffer.h"
#include "paint/fixed.h"

namespace marq::gfx::raster {

/// One corner of a triangle after projection and viewport mapping.
struct RasterVertex {
    Q4 x, y;                    ///< window position, pixel (i, j) spans [i, i+1) x [j, j+1)
    Q24 depth;                  ///< window depth in [0,1]; smaller is nearer
    Q16 w;                      ///< clip w (the eye-space distance), > 0
    std::array<Q12, 4> rgba{};  ///< colour in [0,1]
    Q12 u, v;                   ///< texture coordinates in texture widths (repeat)
};

/// One value per pixel in Q24 (raw), cleared to the far plane.
class DepthBuffer {
public:
    DepthBuffer(int width, int height)
        : width_(width), height_(height), depth_(static_cast<std::size_t>(width) * height) {
        clear();
    }
    void clear() { std::fill(depth_.begin(), depth_.end(), kFar); }
    std::uint32_t* row(int y) { return depth_.data() + static_cast<std::ptrdiff_t>(y) * width_; }
    int width() const { return width_; }
    int height() const { return height_; }

    static constexpr std::uint32_t kFar = 1U << 24;

private:
    int width_, height_;
    std::vector<std::uint32_t> depth_;
};

struct TriangleState {
    const Texture* texture = nullptr;  ///< null: colour only
    bool blend = false;                ///< source-over with the texel/vertex alpha
};

/// Draws the triangle where it covers pixel centres and passes the depth
/// test (less). Either winding; culling is the caller's. Does not allocate.
void drawTriangle(const FramebufferView& target, DepthBuffer& depth, const RasterVertex& a,
                  const RasterVertex& b, const RasterVertex& c, const TriangleState& state);

}  // namespace marq::gfx::raster
