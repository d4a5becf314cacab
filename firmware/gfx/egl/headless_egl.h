#pragma once
/// \file
/// A GLES2 context without a window: Mesa's surfaceless platform where the
/// client offers it (llvmpipe needs no GPU), else the default display with a
/// 1x1 pbuffer. Rendering goes to framebuffer objects.

#include <EGL/egl.h>

#include <string>

namespace marq::gfx::egl {

class HeadlessEgl {
public:
    /// Throws marq::Error naming the step that failed (no display, no
    /// GLES2 config, context creation) and the EGL error code.
    HeadlessEgl();
    ~HeadlessEgl();
    HeadlessEgl(const HeadlessEgl&) = delete;
    HeadlessEgl& operator=(const HeadlessEgl&) = delete;

    /// "surfaceless" or "pbuffer".
    const std::string& platform() const { return platform_; }
    /// GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    const std::string& renderer() const { return renderer_; }
    /// Whether the GL context offers this extension.
    bool hasGlExtension(const char* name) const;
    bool hasEglExtension(const char* name) const;

private:
    EGLDisplay display_ = EGL_NO_DISPLAY;
    EGLContext context_ = EGL_NO_CONTEXT;
    EGLSurface surface_ = EGL_NO_SURFACE;
    std::string platform_;
    std::string renderer_;
    std::string glExtensions_;
    std::string eglExtensions_;
};

}  // namespace marq::gfx::egl
