#include "egl/headless_egl.h"

#include <EGL/eglext.h>
#include <GLES2/gl2.h>

#include <string>

#include "marq/base/error.h"

namespace marq::gfx::egl {

HeadlessEgl::HeadlessEgl() {
    const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    const std::string client = clientExtensions != nullptr ? clientExtensions : "";
    if (extensionListHas(client, "EGL_MESA_platform_surfaceless") &&
        extensionListHas(client, "EGL_EXT_platform_base")) {
        auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
            eglGetProcAddress("eglGetPlatformDisplayEXT"));
        if (getPlatformDisplay != nullptr) {
            display_ =
                getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
            platform_ = "surfaceless";
        }
    }
    if (display_ == EGL_NO_DISPLAY) {
        display_ = eglGetDisplay(EGL_DEFAULT_DISPLAY);
        platform_ = "pbuffer";
    }
    if (display_ == EGL_NO_DISPLAY) throw Error(eglErrorText("getting a display"));
    EGLint major = 0;
    EGLint minor = 0;
    if (eglInitialize(display_, &major, &minor) == EGL_FALSE) {
        display_ = EGL_NO_DISPLAY;
        throw Error(eglErrorText("eglInitialize on the " + platform_ + " platform"));
    }
    const char* displayExtensions = eglQueryString(display_, EGL_EXTENSIONS);
    eglExtensions_ = displayExtensions != nullptr ? displayExtensions : "";
    const bool surfaceless = platform_ == "surfaceless" ||
                             extensionListHas(eglExtensions_, "EGL_KHR_surfaceless_context");
    const EGLint configAttributes[] = {EGL_SURFACE_TYPE,
                                       surfaceless ? 0 : EGL_PBUFFER_BIT,
                                       EGL_RENDERABLE_TYPE,
                                       EGL_OPENGL_ES2_BIT,
                                       EGL_RED_SIZE,
                                       8,
                                       EGL_GREEN_SIZE,
                                       8,
                                       EGL_BLUE_SIZE,
                                       8,
                                       EGL_NONE};
    EGLConfig config = nullptr;
    EGLint count = 0;
    if (eglBindAPI(EGL_OPENGL_ES_API) == EGL_FALSE ||
        eglChooseConfig(display_, configAttributes, &config, 1, &count) == EGL_FALSE || count < 1) {
        const std::string message = eglErrorText("choosing a GLES2 config");
        eglTerminate(display_);
        throw Error(message);
    }
    const EGLint contextAttributes[] = {EGL_CONTEXT_CLIENT_VERSION, 2, EGL_NONE};
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, contextAttributes);
    if (context_ == EGL_NO_CONTEXT) {
        const std::string message = eglErrorText("creating a GLES2 context");
        eglTerminate(display_);
        throw Error(message);
    }
    if (!surfaceless) {
        const EGLint pbufferAttributes[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
        surface_ = eglCreatePbufferSurface(display_, config, pbufferAttributes);
    }
    if ((!surfaceless && surface_ == EGL_NO_SURFACE) ||
        eglMakeCurrent(display_, surface_, surface_, context_) == EGL_FALSE) {
        const std::string message = eglErrorText("making the context current");
        eglDestroyContext(display_, context_);
        eglTerminate(display_);
        throw Error(message);
    }
    readGlStrings();
}

HeadlessEgl::~HeadlessEgl() {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (surface_ != EGL_NO_SURFACE) eglDestroySurface(display_, surface_);
    eglDestroyContext(display_, context_);
    eglTerminate(display_);
}

}  // namespace marq::gfx::egl
