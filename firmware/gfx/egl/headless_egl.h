#pragma once
/// \file
/// A GLES2 context without a window: Mesa's surfaceless platform where the
/// client offers it (llvmpipe needs no GPU), else the default display with a
/// 1x1 pbuffer. Rendering goes to framebuffer objects.

#include <EGL/egl.h>

#include "egl/egl_context.h"

namespace marq::gfx::egl {

class HeadlessEgl final : public EglContext {
public:
    /// Throws marq::Error naming the step that failed (no display, no
    /// GLES2 config, context creation) and the EGL error code.
    HeadlessEgl();
    ~HeadlessEgl() override;
    HeadlessEgl(const HeadlessEgl&) = delete;
    HeadlessEgl& operator=(const HeadlessEgl&) = delete;

    EGLDisplay display() const override { return display_; }

private:
    EGLDisplay display_ = EGL_NO_DISPLAY;
    EGLContext context_ = EGL_NO_CONTEXT;
    EGLSurface surface_ = EGL_NO_SURFACE;
};

}  // namespace marq::gfx::egl
