#pragma once
/// \file
/// Compositor::drawRects on GLES2: a RectList's rectangles as two triangles
/// each, in pixel coordinates, kRectBatch per draw call (one call for any
/// overlay marq draws: a labelled marker is about 700 rectangles).

#include <cstddef>
#include <vector>

#include "egl/gl_program.h"
#include "marq/gfx/canvas.h"

namespace marq::gfx::egl {

class RectBatch {
public:
    /// Rectangles per draw call; a longer RectList is drawn in several.
    static constexpr std::size_t kRectBatch = 8192;

    /// `program` (the rectangle shaders) is borrowed and must outlive this.
    RectBatch(int width, int height, const GlProgram& program);
    /// Into the bound framebuffer, with depth test and blending off.
    void draw(const RectList& rects);

private:
    void add(const SolidRect& rect);
    void flush();

    int width_, height_;
    const GlProgram& program_;
    std::vector<float> floats_;  ///< reserved once: kRectBatch rectangles
};

}  // namespace marq::gfx::egl
