#pragma once
/// \file
/// The GLES2 half of Compositor::drawLayer: the widget layer as a texture
/// (re-uploading only the rows that changed), drawn as one quad per run of
/// rows with the same ink span, blended premultiplied source-over, which is
/// the arithmetic of blendLayer() on the CPU.

#include <GLES2/gl2.h>

#include <cstdint>
#include <vector>

#include "egl/gl_program.h"
#include "marq/gfx/canvas.h"

namespace marq::gfx::egl {

class GlLayer {
public:
    /// Needs a current GLES2 context.
    GlLayer(int width, int height);
    ~GlLayer();
    GlLayer(const GlLayer&) = delete;
    GlLayer& operator=(const GlLayer&) = delete;

    /// Into the bound framebuffer (width x height, rows down in NDC y).
    void draw(const LayerView& layer);

private:
    void upload(const LayerView& layer);

    int width_, height_;
    GlProgram program_;
    GLuint texture_ = 0;
    int textureWidth_ = 0, textureHeight_ = 0;
    std::uint64_t generation_ = 0;
    std::vector<float> vertices_;
};

}  // namespace marq::gfx::egl
