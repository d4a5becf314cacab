#include "egl/dmabuf_import.h"

#include <sys/stat.h>

#include <sstream>

#include "marq/base/log.h"

namespace marq::gfx::egl {
namespace {

// drm_fourcc.h's codes, spelled out: the EGL backend builds without libdrm.
constexpr EGLint fourcc(char a, char b, char c, char d) {
    return static_cast<EGLint>(
        static_cast<std::uint32_t>(a) | (static_cast<std::uint32_t>(b) << 8) |
        (static_cast<std::uint32_t>(c) << 16) | (static_cast<std::uint32_t>(d) << 24));
}
constexpr EGLint kDrmFormatR8 = fourcc('R', '8', ' ', ' ');
constexpr EGLint kDrmFormatGr88 = fourcc('G', 'R', '8', '8');

std::string hex(EGLint code) {
    std::ostringstream out;
    out << "0x" << std::hex << code;
    return out.str();
}

}  // namespace

bool isSoftwareRenderer(const std::string& renderer) {
    return renderer.find("llvmpipe") != std::string::npos ||
           renderer.find("softpipe") != std::string::npos;
}

DmabufImporter::DmabufImporter(const EglContext& context) : display_(context.display()) {
    if (!context.hasEglExtension("EGL_EXT_image_dma_buf_import")) {
        reason_ = "EGL_EXT_image_dma_buf_import not offered";
    } else if (!context.hasEglExtension("EGL_KHR_image_base")) {
        reason_ = "EGL_KHR_image_base not offered";
    } else if (!context.hasGlExtension("GL_OES_EGL_image")) {
        reason_ = "GL_OES_EGL_image not offered";
    } else if (isSoftwareRenderer(context.renderer())) {
        // A CPU rasterizer reads the pixels from memory either way, so
        // import saves no copy; and Mesa 22.3's kms_swrast on vkms creates
        // the image of a vivid dma-buf and then crashes sampling it
        // (SIGSEGV in the first draw, hil/run kms-egl, 2026-12-13).
        reason_ = "software renderer " + context.renderer() + ": nothing to save";
    } else {
        createImage_ =
            reinterpret_cast<PFNEGLCREATEIMAGEKHRPROC>(eglGetProcAddress("eglCreateImageKHR"));
        destroyImage_ =
            reinterpret_cast<PFNEGLDESTROYIMAGEKHRPROC>(eglGetProcAddress("eglDestroyImageKHR"));
        imageTargetTexture_ = reinterpret_cast<PFNGLEGLIMAGETARGETTEXTURE2DOESPROC>(
            eglGetProcAddress("glEGLImageTargetTexture2DOES"));
        available_ =
            createImage_ != nullptr && destroyImage_ != nullptr && imageTargetTexture_ != nullptr;
        if (!available_) reason_ = "the EGLImage entry points are missing";
    }
}

DmabufImporter::~DmabufImporter() {
    for (Entry& entry : entries_) release(entry);
}

void DmabufImporter::release(Entry& entry) {
    if (entry.texture != 0) glDeleteTextures(1, &entry.texture);
    if (entry.image != EGL_NO_IMAGE_KHR) destroyImage_(display_, entry.image);
    entry = Entry{};
}

GLuint DmabufImporter::textureFor(const capture::Frame& frame) {
    const capture::Plane& luma = frame.luma();
    if (!available_ || luma.dmabufFd < 0 || capture::isPackedRgb(frame.format)) return 0;
    struct stat status {};
    if (fstat(luma.dmabufFd, &status) != 0) return 0;
    const auto inode = static_cast<std::uint64_t>(status.st_ino);
    ++uses_;
    Entry* slot = &entries_[0];
    for (Entry& entry : entries_) {
        if (entry.fd == luma.dmabufFd && entry.inode == inode &&
            entry.offset == luma.dmabufOffset && entry.stride == luma.stride &&
            entry.width == frame.width && entry.height == frame.height &&
            entry.format == frame.format) {
            entry.lastUse = uses_;
            return entry.refused ? 0 : entry.texture;
        }
        // An empty slot, else the one used longest ago.
        if (slot->fd >= 0 && (entry.fd < 0 || entry.lastUse < slot->lastUse)) slot = &entry;
    }
    release(*slot);
    slot->fd = luma.dmabufFd;
    slot->inode = inode;
    slot->offset = luma.dmabufOffset;
    slot->stride = luma.stride;
    slot->width = frame.width;
    slot->height = frame.height;
    slot->format = frame.format;
    slot->lastUse = uses_;
    slot->refused = !import(*slot);
    return slot->refused ? 0 : slot->texture;
}

bool DmabufImporter::import(Entry& entry) {
    const bool yuyv = entry.format == capture::PixelFormat::Yuyv;
    const EGLint attributes[] = {EGL_WIDTH,
                                 entry.width,
                                 EGL_HEIGHT,
                                 entry.height,
                                 EGL_LINUX_DRM_FOURCC_EXT,
                                 yuyv ? kDrmFormatGr88 : kDrmFormatR8,
                                 EGL_DMA_BUF_PLANE0_FD_EXT,
                                 entry.fd,
                                 EGL_DMA_BUF_PLANE0_OFFSET_EXT,
                                 static_cast<EGLint>(entry.offset),
                                 EGL_DMA_BUF_PLANE0_PITCH_EXT,
                                 entry.stride,
                                 EGL_NONE};
    const char* as = yuyv ? "GR88" : "R8";
    entry.image =
        createImage_(display_, EGL_NO_CONTEXT, EGL_LINUX_DMA_BUF_EXT, nullptr, attributes);
    if (entry.image == EGL_NO_IMAGE_KHR) {
        MARQ_LOG(Warning) << "egl compositor: importing dma-buf fd " << entry.fd << " as " << as
                          << " " << entry.width << "x" << entry.height << " (pitch " << entry.stride
                          << ") failed: EGL error " << hex(eglGetError())
                          << "; this buffer is uploaded";
        return false;
    }
    glGenTextures(1, &entry.texture);
    glBindTexture(GL_TEXTURE_2D, entry.texture);
    while (glGetError() != GL_NO_ERROR) {
    }
    imageTargetTexture_(GL_TEXTURE_2D, entry.image);
    if (const GLenum error = glGetError(); error != GL_NO_ERROR) {
        MARQ_LOG(Warning) << "egl compositor: binding the EGLImage of dma-buf fd " << entry.fd
                          << " to a texture failed: GL error " << hex(static_cast<EGLint>(error))
                          << "; this buffer is uploaded";
        return false;
    }
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    ++imported_;
    MARQ_LOG(Info) << "egl compositor: imported dma-buf fd " << entry.fd << " (offset "
                   << entry.offset << ", pitch " << entry.stride << ") as " << as << " EGLImage "
                   << entry.width << "x" << entry.height;
    return true;
}

}  // namespace marq::gfx::egl
