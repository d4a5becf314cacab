#pragma once
/// \file
/// The "egl" backend: OpenGL ES 2 on a headless EGL context, rendering into
/// a framebuffer object that finish() reads back into memory. Video is a
/// luminance texture (uploaded per frame; llvmpipe offers no dma-buf
/// import), the 3D scene is depth-tested, the overlay's rectangles are
/// batched into one draw.
///
/// The "egl-kms" backend is the same renderer on a GBM window surface on the
/// display (egl/gbm_egl.h): finish() draws the picture into the window,
/// swaps and page-flips, and returns the scanout buffer's memory.

#include <memory>

#include "egl/egl_context.h"
#include "marq/gfx/compositor.h"

namespace marq::gfx {

/// Throws marq::Error when no EGL display or GLES2 context can be made.
std::unique_ptr<Compositor> createEglCompositor(const CompositorConfig& config);
/// The renderer on a context made elsewhere (current on this thread).
std::unique_ptr<Compositor> createEglCompositor(const CompositorConfig& config,
                                                std::unique_ptr<egl::EglContext> context);
/// "egl-kms": GLES2 on the DRM device through GBM. Throws marq::Error naming
/// what is missing (DRM device, GBM, EGL's GBM platform).
std::unique_ptr<Compositor> createEglKmsCompositor(const CompositorConfig& config);

}  // namespace marq::gfx
