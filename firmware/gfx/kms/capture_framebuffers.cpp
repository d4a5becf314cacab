#include "kms/capture_framebuffers.h"

#include <drm_fourcc.h>
#include <sys/stat.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <cerrno>
#include <cstring>

namespace marq::gfx::kms {
namespace {

int planesOf(capture::PixelFormat format) {
    switch (format) {
        case capture::PixelFormat::Nv12: return 2;
        case capture::PixelFormat::Yuv420: return 3;
        default: return 1;
    }
}

std::string failed(const char* call, int err) {
    return std::string(call) + " failed: " + std::strerror(err) + " (errno " + std::to_string(err) +
           ")";
}

}  // namespace

std::uint32_t drmFormatOf(capture::PixelFormat format) {
    switch (format) {
        case capture::PixelFormat::Yuv420: return DRM_FORMAT_YUV420;
        case capture::PixelFormat::Nv12: return DRM_FORMAT_NV12;
        case capture::PixelFormat::Yuyv: return DRM_FORMAT_YUYV;
        // DRM names packed formats by the little-endian word: bytes R, G, B
        // are BGR888.
        case capture::PixelFormat::Rgb24: return DRM_FORMAT_BGR888;
        case capture::PixelFormat::Bgr24: return DRM_FORMAT_RGB888;
        case capture::PixelFormat::Rgb565: return DRM_FORMAT_RGB565;
        case capture::PixelFormat::Grey: return 0;
    }
    return 0;
}

CaptureFramebuffers::~CaptureFramebuffers() {
    for (Entry& entry : entries_) release(entry);
}

void CaptureFramebuffers::release(Entry& entry) {
    if (entry.framebuffer != 0) drmModeRmFB(fd_, entry.framebuffer);
    entry = Entry{};
}

std::uint32_t CaptureFramebuffers::framebufferFor(const capture::Frame& frame, std::uint32_t keepA,
                                                  std::uint32_t keepB, std::string& whyNot) {
    const capture::Plane& first = frame.planes[0];
    struct stat status {};
    if (first.dmabufFd < 0 || fstat(first.dmabufFd, &status) != 0) {
        whyNot = "the frame has no dma-buf";
        return 0;
    }
    const auto inode = static_cast<std::uint64_t>(status.st_ino);
    ++uses_;
    Entry* slot = nullptr;
    for (Entry& entry : entries_) {
        if (entry.fd == first.dmabufFd && entry.inode == inode &&
            entry.offset == first.dmabufOffset && entry.stride == first.stride &&
            entry.width == frame.width && entry.height == frame.height &&
            entry.format == frame.format) {
            entry.lastUse = uses_;
            return entry.framebuffer;
        }
        const bool onScreen =
            entry.fd >= 0 && (entry.framebuffer == keepA || entry.framebuffer == keepB);
        if (onScreen) continue;
        // An empty slot, else the one used longest ago.
        if (slot == nullptr || (slot->fd >= 0 && (entry.fd < 0 || entry.lastUse < slot->lastUse))) {
            slot = &entry;
        }
    }
    if (slot == nullptr) {
        whyNot = "every cached framebuffer is on screen";
        return 0;
    }
    release(*slot);
    if (!make(*slot, frame, whyNot)) return 0;
    slot->fd = first.dmabufFd;
    slot->inode = inode;
    slot->offset = first.dmabufOffset;
    slot->stride = first.stride;
    slot->width = frame.width;
    slot->height = frame.height;
    slot->format = frame.format;
    slot->lastUse = uses_;
    ++added_;
    return slot->framebuffer;
}

bool CaptureFramebuffers::make(Entry& entry, const capture::Frame& frame, std::string& whyNot) {
    const std::uint32_t format = drmFormatOf(frame.format);
    const int planes = planesOf(frame.format);
    if (format == 0) {
        whyNot = std::string(capture::pixelFormatName(frame.format)) + " has no DRM format";
        return false;
    }
    if (frame.planeCount < planes) {
        whyNot = "the frame has " + std::to_string(frame.planeCount) + " of its " +
                 std::to_string(planes) + " planes";
        return false;
    }
    std::uint32_t handles[4] = {0, 0, 0, 0};
    std::uint32_t pitches[4] = {0, 0, 0, 0};
    std::uint32_t offsets[4] = {0, 0, 0, 0};
    bool imported = true;
    for (int i = 0; i < planes && imported; ++i) {
        const capture::Plane& plane = frame.planes[static_cast<std::size_t>(i)];
        if (plane.dmabufFd < 0) {
            whyNot = "plane " + std::to_string(i) + " has no dma-buf";
            imported = false;
        } else if (i > 0 &&
                   plane.dmabufFd == frame.planes[static_cast<std::size_t>(i - 1)].dmabufFd) {
            handles[i] = handles[i - 1];  // planes in one dma-buf (single-planar NV12)
        } else if (drmPrimeFDToHandle(fd_, plane.dmabufFd, &handles[i]) != 0) {
            whyNot = failed("drmPrimeFDToHandle", errno);
            imported = false;
        }
        pitches[i] = static_cast<std::uint32_t>(plane.stride);
        offsets[i] = plane.dmabufOffset;
    }
    if (imported && drmModeAddFB2(fd_, static_cast<std::uint32_t>(frame.width),
                                  static_cast<std::uint32_t>(frame.height), format, handles,
                                  pitches, offsets, &entry.framebuffer, 0) != 0) {
        whyNot = failed("drmModeAddFB2", errno);
        entry.framebuffer = 0;
    }
    // The framebuffer holds the buffer objects; the handles are not needed
    // (a dma-buf imported twice gives the same handle: close it once).
    for (int i = 0; i < planes; ++i) {
        bool closed = handles[i] == 0;
        for (int k = 0; k < i && !closed; ++k) closed = handles[k] == handles[i];
        if (!closed) drmCloseBufferHandle(fd_, handles[i]);
    }
    return entry.framebuffer != 0;
}

}  // namespace marq::gfx::kms
