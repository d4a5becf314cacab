#pragma once
/// \file
/// The "egl" backend: OpenGL ES 2 on a headless EGL context, rendering into
/// a framebuffer object that finish() reads back into memory. Video is a
/// luminance texture (uploaded per frame; llvmpipe offers no dma-buf
/// import), the 3D scene is depth-tested, the overlay's rectangles are
/// batched into one draw.

#include <memory>

#include "marq/gfx/compositor.h"

namespace marq::gfx {

/// Throws marq::Error when no EGL display or GLES2 context can be made.
std::unique_ptr<Compositor> createEglCompositor(const CompositorConfig& config);

}  // namespace marq::gfx
