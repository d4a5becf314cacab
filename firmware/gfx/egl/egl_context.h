#pragma once
/// \file
/// What the GLES2 renderer needs from an EGL context, whoever made it: the
/// headless one (HeadlessEgl: the compositor renders into an FBO and reads it
/// back) or one with a window surface on a display (GbmEgl: the frame is
/// shown by present()).

#include <EGL/egl.h>

#include <string>

#include "marq/gfx/framebuffer.h"

namespace marq::gfx::egl {

class EglContext {
public:
    EglContext() = default;
    virtual ~EglContext() = default;
    EglContext(const EglContext&) = delete;
    EglContext& operator=(const EglContext&) = delete;

    /// "surfaceless", "pbuffer", "gbm /dev/dri/card1 (vkms)".
    const std::string& platform() const { return platform_; }
    /// GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 128 bits)".
    const std::string& renderer() const { return renderer_; }
    bool hasGlExtension(const char* name) const;
    bool hasEglExtension(const char* name) const;
    /// The initialised display the context lives on (for EGLImages).
    virtual EGLDisplay display() const = 0;

    /// Whether frames go to a window surface (framebuffer 0) and present().
    virtual bool hasWindow() const { return false; }
    /// The window surface's size; the picture is centred in it.
    virtual int windowWidth() const { return 0; }
    virtual int windowHeight() const { return 0; }
    /// Before a frame is drawn: waits until the window can take one.
    virtual void beginFrame() {}
    /// Shows what was drawn into framebuffer 0. Returns the picture's area
    /// of the buffer just committed, read from its memory, or an empty view
    /// when the buffer cannot be mapped (the caller then reads its FBO).
    virtual FramebufferView present() { return {}; }

protected:
    /// After eglMakeCurrent: GL_RENDERER and GL_EXTENSIONS.
    void readGlStrings();

    std::string platform_;
    std::string renderer_;
    std::string glExtensions_;
    std::string eglExtensions_;
};

/// Whether a space-separated extension list names `name` exactly.
bool extensionListHas(const std::string& list, const char* name);
/// "EGL: WHAT failed (error 0x3003)" with eglGetError().
std::string eglErrorText(const std::string& what);

}  // namespace marq::gfx::egl
