#pragma once
/// \file
/// Draws a DrawList with the fixed-point triangle rasterizer: per-vertex
/// transform and light (the same formula the GL backend's shader uses),
/// clipping in homogeneous coordinates, back-face culling, then
/// raster::drawTriangle into any XRGB target (memory or a scanout buffer).

#include <vector>

#include "marq/gfx/draw_list.h"
#include "marq/gfx/framebuffer.h"
#include "paint/triangle.h"

namespace marq::gfx::raster {

class MeshRenderer {
public:
    MeshRenderer(int width, int height);

    /// Starts a frame: the depth buffer is cleared by the frame's first
    /// draw(), so frames without 3D content do not pay for it.
    void beginFrame() { depthCleared_ = false; }

    /// `projection` maps the eye frame to clip coordinates with NDC y down
    /// (projectionFor()). Allocates only when a mesh has more vertices than
    /// any drawn before.
    void draw(const FramebufferView& target, const DrawList& list, const Mat4f& projection);

    /// Triangles that reached the rasterizer in the last draw() (after
    /// culling and clipping), for tests and the profiling overlay.
    long trianglesDrawn() const { return trianglesDrawn_; }

private:
    struct ClipVertex {
        Vec4f clip;
        Vec4f rgba;
        Vec2f uv;
    };

    void drawItem(const FramebufferView& target, const DrawItem& item, const DrawList& list,
                  const Mat4f& projection);
    void drawClipped(const FramebufferView& target, const ClipVertex& a, const ClipVertex& b,
                     const ClipVertex& c, const TriangleState& state);
    void rasterize(const FramebufferView& target, const ClipVertex* polygon, int count,
                   const TriangleState& state);

    int width_, height_;
    DepthBuffer depth_;
    std::vector<ClipVertex> transformed_;
    long trianglesDrawn_ = 0;
    bool depthCleared_ = false;
};

}  // namespace marq::gfx::raster
