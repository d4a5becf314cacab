#pragma once
/// \file
/// The "egl" backend: OpenGL ES 2 on a headless EGL context, rendering into
/// a framebuffer object that finish() reads back into memory. Video is drawn
/// in colour from the frame's own planes (one texture per plane, converted
/// by the fragment shader with the CPU's BT.601 integers, docs/gfx.md); the
/// luminance plane is the capture buffer's dma-buf imported as an EGLImage
/// where the display offers EGL_EXT_image_dma_buf_import and GL
/// GL_OES_EGL_image on a GPU (egl/dmabuf_import.h, once per buffer),
/// uploaded per frame otherwise (llvmpipe/kms_swrast, a file source without
/// dma-buf); the log says which at info. The 3D scene is depth-tested,
/// a RectList's rectangles are batched into one draw.
///
/// The "egl-kms" backend is the same renderer on a GBM window surface on the
/// display (egl/gbm_egl.h): finish() draws the picture into the window,
/// swaps and page-flips, and returns the scanout buffer's memory.

#include <cstdint>
#include <memory>

#include "egl/egl_context.h"
#include "marq/gfx/compositor.h"

namespace marq::gfx {

/// How the video frames reached the GPU so far.
struct GlesVideoCounters {
    std::uint64_t imported = 0;  ///< drawn from an imported dma-buf (no copy)
    std::uint64_t uploaded = 0;  ///< copied into the texture (glTexSubImage2D)
    bool importOffered = false;  ///< the display and GL can import dma-bufs
};

class GlesCompositor : public Compositor {
public:
    virtual GlesVideoCounters videoCounters() const = 0;
};

/// Throws marq::Error when no EGL display or GLES2 context can be made.
std::unique_ptr<GlesCompositor> createEglCompositor(const CompositorConfig& config);
/// The renderer on a context made elsewhere (current on this thread).
std::unique_ptr<GlesCompositor> createEglCompositor(const CompositorConfig& config,
                                                    std::unique_ptr<egl::EglContext> context);
/// "egl-kms": GLES2 on the DRM device through GBM. Throws marq::Error naming
/// what is missing (DRM device, GBM, EGL's GBM platform).
std::unique_ptr<GlesCompositor> createEglKmsCompositor(const CompositorConfig& config);

}  // namespace marq::gfx
