#include "egl/gbm_egl.h"

#include <EGL/eglext.h>
#include <drm_fourcc.h>
#include <xf86drm.h>

#include <cerrno>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "egl/egl_compositor.h"
#include "marq/base/error.h"
#include "marq/base/log.h"

namespace marq::gfx::egl {
namespace {

kms::KmsDevice openDevice(const std::string& path) {
    try {
        return kms::KmsDevice(path);
    } catch (const Error& e) {
        throw Error(std::string("egl-kms: ") + e.what());
    }
}

void destroyFramebuffer(gbm_bo* bo, void* data) {
    const int fd = gbm_device_get_fd(gbm_bo_get_device(bo));
    drmModeRmFB(fd, static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(data)));
}

}  // namespace

GbmEgl::GbmEgl(const CompositorConfig& config)
    : device_(openDevice(config.device)),
      flips_(device_.fd(), device_.framePeriodNs(), device_.path()) {
    const drmModeModeInfo& mode = device_.mode();
    if (config.width > mode.hdisplay || config.height > mode.vdisplay) {
        throw Error("egl-kms: the " + std::to_string(config.width) + "x" +
                    std::to_string(config.height) + " picture does not fit the " +
                    std::to_string(mode.hdisplay) + "x" + std::to_string(mode.vdisplay) +
                    " mode of " + device_.connectorName() + " (" + device_.path() + ")");
    }
    width_ = config.width;
    height_ = config.height;
    left_ = (mode.hdisplay - width_) / 2;
    top_ = (mode.vdisplay - height_) / 2;
    platform_ = "gbm " + device_.path() + " (" + device_.driver() + ")";
    gbm_ = gbm_create_device(device_.fd());
    if (gbm_ == nullptr) {
        throw Error("egl-kms: gbm_create_device on " + device_.path() + " (" + device_.driver() +
                    ") failed: no GBM backend for this device");
    }
    surface_ = gbm_surface_create(gbm_, mode.hdisplay, mode.vdisplay, GBM_FORMAT_XRGB8888,
                                  GBM_BO_USE_SCANOUT | GBM_BO_USE_RENDERING);
    if (surface_ == nullptr) {
        gbm_device_destroy(gbm_);
        throw Error("egl-kms: gbm_surface_create (" + std::to_string(mode.hdisplay) + "x" +
                    std::to_string(mode.vdisplay) + " XRGB8888, scanout) failed on " +
                    device_.path());
    }
    try {
        createEgl();
    } catch (...) {
        if (display_ != EGL_NO_DISPLAY) eglTerminate(display_);
        gbm_surface_destroy(surface_);
        gbm_device_destroy(gbm_);
        throw;
    }
    request_ = drmModeAtomicAlloc();
    drmModeModeInfo modeCopy = mode;
    if (drmModeCreatePropertyBlob(device_.fd(), &modeCopy, sizeof modeCopy, &modeBlob_) != 0) {
        throw Error::fromErrno("egl-kms: creating the mode blob", errno);
    }
}

void GbmEgl::createEgl() {
    const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    const std::string client = clientExtensions != nullptr ? clientExtensions : "";
    if (!extensionListHas(client, "EGL_KHR_platform_gbm") &&
        !extensionListHas(client, "EGL_MESA_platform_gbm")) {
        throw Error("egl-kms: EGL has no GBM platform (EGL_KHR_platform_gbm); client extensions: " +
                    (client.empty() ? std::string("none") : client));
    }
    auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    auto createWindow = reinterpret_cast<PFNEGLCREATEPLATFORMWINDOWSURFACEEXTPROC>(
        eglGetProcAddress("eglCreatePlatformWindowSurfaceEXT"));
    if (getPlatformDisplay == nullptr || createWindow == nullptr) {
        throw Error("egl-kms: EGL lacks eglGetPlatformDisplayEXT (EGL_EXT_platform_base)");
    }
    display_ = getPlatformDisplay(EGL_PLATFORM_GBM_KHR, gbm_, nullptr);
    if (display_ == EGL_NO_DISPLAY) throw Error(eglErrorText("egl-kms: the GBM display"));
    EGLint major = 0;
    EGLint minor = 0;
    if (eglInitialize(display_, &major, &minor) == EGL_FALSE) {
        const std::string message = eglErrorText("egl-kms: eglInitialize on " + platform_);
        display_ = EGL_NO_DISPLAY;
        throw Error(message);
    }
    const char* displayExtensions = eglQueryString(display_, EGL_EXTENSIONS);
    eglExtensions_ = displayExtensions != nullptr ? displayExtensions : "";
    const EGLint attributes[] = {EGL_SURFACE_TYPE,
                                 EGL_WINDOW_BIT,
                                 EGL_RENDERABLE_TYPE,
                                 EGL_OPENGL_ES2_BIT,
                                 EGL_RED_SIZE,
                                 8,
                                 EGL_GREEN_SIZE,
                                 8,
                                 EGL_BLUE_SIZE,
                                 8,
                                 EGL_NONE};
    EGLint count = 0;
    if (eglBindAPI(EGL_OPENGL_ES_API) == EGL_FALSE ||
        eglChooseConfig(display_, attributes, nullptr, 0, &count) == EGL_FALSE || count < 1) {
        throw Error(eglErrorText("egl-kms: choosing a GLES2 window config"));
    }
    std::vector<EGLConfig> configs(static_cast<std::size_t>(count));
    eglChooseConfig(display_, attributes, configs.data(), count, &count);
    // The surface's buffers are XRGB8888: the config must render that.
    EGLConfig chosen = nullptr;
    for (EGLint i = 0; i < count && chosen == nullptr; ++i) {
        EGLint visual = 0;
        if (eglGetConfigAttrib(display_, configs[static_cast<std::size_t>(i)], EGL_NATIVE_VISUAL_ID,
                               &visual) == EGL_TRUE &&
            static_cast<std::uint32_t>(visual) == GBM_FORMAT_XRGB8888) {
            chosen = configs[static_cast<std::size_t>(i)];
        }
    }
    if (chosen == nullptr) {
        throw Error("egl-kms: none of the " + std::to_string(count) +
                    " GLES2 window configs renders XRGB8888 on " + platform_);
    }
    const EGLint contextAttributes[] = {EGL_CONTEXT_CLIENT_VERSION, 2, EGL_NONE};
    context_ = eglCreateContext(display_, chosen, EGL_NO_CONTEXT, contextAttributes);
    if (context_ == EGL_NO_CONTEXT) throw Error(eglErrorText("egl-kms: creating a GLES2 context"));
    window_ = createWindow(display_, chosen, surface_, nullptr);
    if (window_ == EGL_NO_SURFACE) {
        throw Error(eglErrorText("egl-kms: creating the window surface on the gbm_surface"));
    }
    if (eglMakeCurrent(display_, window_, window_, context_) == EGL_FALSE) {
        throw Error(eglErrorText("egl-kms: making the context current"));
    }
    readGlStrings();
}

GbmEgl::~GbmEgl() {
    try {
        flips_.wait();
    } catch (const Error& e) {
        MARQ_LOG(Warning) << e.what();
    }
    if (const std::string summary = flips_.summary(); !summary.empty()) {
        MARQ_LOG(Notice) << "egl-kms: " << summary;
    }
    unmap();
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroySurface(display_, window_);
    eglDestroyContext(display_, context_);
    eglTerminate(display_);
    if (queued_ != nullptr) gbm_surface_release_buffer(surface_, queued_);
    if (shown_ != nullptr) gbm_surface_release_buffer(surface_, shown_);
    gbm_surface_destroy(surface_);
    gbm_device_destroy(gbm_);
    if (request_ != nullptr) drmModeAtomicFree(request_);
    if (modeBlob_ != 0) drmModeDestroyPropertyBlob(device_.fd(), modeBlob_);
}

void GbmEgl::unmap() {
    if (mapped_ != nullptr) gbm_bo_unmap(mapped_, mapData_);
    mapped_ = nullptr;
    mapData_ = nullptr;
}

void GbmEgl::beginFrame() {
    unmap();
    flips_.wait();
    if (queued_ != nullptr) {
        // The flip to `queued_` happened: the buffer it replaced is free.
        if (shown_ != nullptr) gbm_surface_release_buffer(surface_, shown_);
        shown_ = queued_;
        queued_ = nullptr;
    }
}

std::uint32_t GbmEgl::framebufferFor(gbm_bo* bo) {
    if (void* data = gbm_bo_get_user_data(bo)) {
        return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(data));
    }
    const std::uint32_t handles[4] = {gbm_bo_get_handle(bo).u32, 0, 0, 0};
    const std::uint32_t pitches[4] = {gbm_bo_get_stride(bo), 0, 0, 0};
    const std::uint32_t offsets[4] = {0, 0, 0, 0};
    std::uint32_t framebuffer = 0;
    if (drmModeAddFB2(device_.fd(), gbm_bo_get_width(bo), gbm_bo_get_height(bo),
                      gbm_bo_get_format(bo), handles, pitches, offsets, &framebuffer, 0) != 0) {
        throw Error::fromErrno("egl-kms: drmModeAddFB2 for a GBM buffer", errno);
    }
    gbm_bo_set_user_data(bo, reinterpret_cast<void*>(static_cast<std::uintptr_t>(framebuffer)),
                         &destroyFramebuffer);
    return framebuffer;
}

void GbmEgl::commit(std::uint32_t framebuffer, bool modeset) {
    drmModeAtomicSetCursor(request_, 0);
    if (modeset) kms::addModeset(request_, device_, modeBlob_);
    kms::addPlane(request_, device_.planes().front(), device_.crtcId(), framebuffer, 0, 0,
                  device_.mode().hdisplay, device_.mode().vdisplay);
    const std::uint32_t flags = modeset ? DRM_MODE_ATOMIC_ALLOW_MODESET
                                        : DRM_MODE_ATOMIC_NONBLOCK | DRM_MODE_PAGE_FLIP_EVENT;
    const int result = drmModeAtomicCommit(device_.fd(), request_, flags, flips_.userData());
    if (result != 0) {
        throw Error::fromErrno(
            modeset ? "egl-kms: the modesetting commit" : "egl-kms: the page-flip commit", -result);
    }
}

FramebufferView GbmEgl::present() {
    beginFrame();
    if (eglSwapBuffers(display_, window_) == EGL_FALSE) {
        throw Error(eglErrorText("egl-kms: eglSwapBuffers"));
    }
    gbm_bo* bo = gbm_surface_lock_front_buffer(surface_);
    if (bo == nullptr) throw Error("egl-kms: gbm_surface_lock_front_buffer gave no buffer");
    const std::uint32_t framebuffer = framebufferFor(bo);
    if (shown_ == nullptr) {
        commit(framebuffer, true);
        shown_ = bo;
        const drmModeModeInfo& mode = device_.mode();
        MARQ_LOG(Notice) << "egl-kms: " << device_.path() << " (" << device_.driver() << ") "
                         << device_.connectorName() << " " << mode.hdisplay << "x" << mode.vdisplay
                         << "@" << mode.vrefresh << " set, picture " << width_ << "x" << height_
                         << " at " << left_ << "," << top_ << ", " << renderer_;
    } else {
        commit(framebuffer, false);
        flips_.queued();
        queued_ = bo;
    }
    if (mapFailed_) return {};
    std::uint32_t stride = 0;
    void* pixels =
        gbm_bo_map(bo, static_cast<std::uint32_t>(left_), static_cast<std::uint32_t>(top_),
                   static_cast<std::uint32_t>(width_), static_cast<std::uint32_t>(height_),
                   GBM_BO_TRANSFER_READ, &stride, &mapData_);
    if (pixels == nullptr) {
        mapFailed_ = true;
        MARQ_LOG(Info) << "egl-kms: the scanout buffers cannot be mapped; finish() reads the "
                          "render target back instead";
        return {};
    }
    mapped_ = bo;
    return {static_cast<Xrgb*>(pixels), width_, height_, static_cast<int>(stride / 4)};
}

}  // namespace marq::gfx::egl

namespace marq::gfx {

std::unique_ptr<GlesCompositor> createEglKmsCompositor(const CompositorConfig& config) {
    return createEglCompositor(config, std::make_unique<egl::GbmEgl>(config));
}

}  // namespace marq::gfx
