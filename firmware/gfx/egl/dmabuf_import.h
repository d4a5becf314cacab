#pragma once
/// \file
/// The camera frame as a GL texture without a copy: the capture buffer's
/// dma-buf (VIDIOC_EXPBUF, capture::Plane::dmabufFd) imported as an EGLImage
/// (EGL_EXT_image_dma_buf_import) and bound to a texture
/// (GL_OES_EGL_image). Only the luminance plane is imported (the compositor
/// uploads NV12's and I420's chroma beside it): R8 for grey, NV12 and I420
/// (their first plane), GR88 for YUYV (Y in the red channel and chroma in
/// green, as the upload path's luminance-alpha texture has them). One image and texture per buffer,
/// made the first time the buffer comes round and kept while its fd names the same dma-buf (fstat:
/// dma-bufs have unique inode numbers, so a reused fd number is noticed), so steady state allocates
/// nothing.

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES2/gl2.h>
#include <GLES2/gl2ext.h>

#include <array>
#include <cstdint>
#include <string>

#include "egl/egl_context.h"
#include "marq/capture/frame.h"

namespace marq::gfx::egl {

/// Mesa's CPU rasterizers (llvmpipe, softpipe): import is not used on them.
bool isSoftwareRenderer(const std::string& renderer);

class DmabufImporter {
public:
    /// At most this many capture buffers are cached (V4L2 sources use 4);
    /// beyond it the least recently used image is dropped.
    static constexpr std::size_t kMaxBuffers = 8;

    explicit DmabufImporter(const EglContext& context);
    ~DmabufImporter();
    DmabufImporter(const DmabufImporter&) = delete;
    DmabufImporter& operator=(const DmabufImporter&) = delete;

    /// Whether the display and GL can import, on a GPU (not on llvmpipe).
    bool available() const { return available_; }
    /// Why not, when !available() ("EGL_EXT_image_dma_buf_import not offered").
    const std::string& unavailableReason() const { return reason_; }

    /// The frame's luminance as a texture sampling Y in .r, or 0 when it
    /// must be uploaded: no import, no dma-buf on the frame, a packed RGB
    /// frame, or the driver refused this buffer (logged once per buffer).
    GLuint textureFor(const capture::Frame& frame);

    /// Buffers imported so far (for tests and logs).
    std::size_t imported() const { return imported_; }

private:
    struct Entry {
        int fd = -1;
        std::uint64_t inode = 0;
        std::uint32_t offset = 0;
        int stride = 0, width = 0, height = 0;
        capture::PixelFormat format = capture::PixelFormat::Grey;
        EGLImageKHR image = EGL_NO_IMAGE_KHR;
        GLuint texture = 0;
        bool refused = false;  ///< the import failed: this buffer is uploaded
        std::uint64_t lastUse = 0;
    };

    void release(Entry& entry);
    bool import(Entry& entry);

    EGLDisplay display_ = EGL_NO_DISPLAY;
    bool available_ = false;
    std::string reason_;
    PFNEGLCREATEIMAGEKHRPROC createImage_ = nullptr;
    PFNEGLDESTROYIMAGEKHRPROC destroyImage_ = nullptr;
    PFNGLEGLIMAGETARGETTEXTURE2DOESPROC imageTargetTexture_ = nullptr;
    std::array<Entry, kMaxBuffers> entries_{};
    std::uint64_t uses_ = 0;
    std::size_t imported_ = 0;
};

}  // namespace marq::gfx::egl
