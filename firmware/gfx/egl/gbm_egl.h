#pragma once
/// \file
/// A GLES2 context whose window is the display: GBM on the DRM device that
/// KmsDevice chose (gbm_create_device on its fd, a scanout gbm_surface of the
/// mode's size), EGL's GBM platform (EGL_KHR_platform_gbm), and atomic page
/// flips of the buffers eglSwapBuffers hands over
/// (gbm_surface_lock_front_buffer, one KMS framebuffer per buffer object,
/// kept in its user data). A buffer goes back to the surface when the flip
/// to its successor has happened. On a display without a GPU Mesa renders
/// with kms_swrast (llvmpipe into dumb buffers).

#include <EGL/egl.h>
#include <gbm.h>
#include <xf86drmMode.h>

#include <cstdint>
#include <string>

#include "egl/egl_context.h"
#include "kms/kms_device.h"
#include "kms/page_flip.h"
#include "marq/gfx/compositor.h"

namespace marq::gfx::egl {

class GbmEgl final : public EglContext {
public:
    /// Uses config.device (empty: the first connected display) and the
    /// picture size. Throws marq::Error naming what is missing: no DRM
    /// device, a picture larger than the mode, no GBM device, no EGL GBM
    /// platform, no config for XRGB8888, no context or window surface.
    explicit GbmEgl(const CompositorConfig& config);
    ~GbmEgl() override;
    GbmEgl(const GbmEgl&) = delete;
    GbmEgl& operator=(const GbmEgl&) = delete;

    EGLDisplay display() const override { return display_; }
    bool hasWindow() const override { return true; }
    int windowWidth() const override { return device_.mode().hdisplay; }
    int windowHeight() const override { return device_.mode().vdisplay; }
    void beginFrame() override;
    FramebufferView present() override;

    const kms::KmsDevice& device() const { return device_; }

private:
    void createEgl();
    std::uint32_t framebufferFor(gbm_bo* bo);
    void commit(std::uint32_t framebuffer, bool modeset);
    void unmap();

    kms::KmsDevice device_;
    int left_ = 0, top_ = 0, width_ = 0, height_ = 0;  ///< the picture in the mode
    gbm_device* gbm_ = nullptr;
    gbm_surface* surface_ = nullptr;
    EGLDisplay display_ = EGL_NO_DISPLAY;
    EGLContext context_ = EGL_NO_CONTEXT;
    EGLSurface window_ = EGL_NO_SURFACE;
    drmModeAtomicReq* request_ = nullptr;
    std::uint32_t modeBlob_ = 0;
    gbm_bo* shown_ = nullptr;   ///< on screen
    gbm_bo* queued_ = nullptr;  ///< committed, its flip pending
    gbm_bo* mapped_ = nullptr;
    void* mapData_ = nullptr;
    bool mapFailed_ = false;
    kms::PageFlips flips_;
};

}  // namespace marq::gfx::egl
