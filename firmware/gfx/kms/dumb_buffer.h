#pragma once
/// \file
/// A CPU-mapped 32-bit scanout buffer (DRM "dumb" buffer; XRGB8888, or
/// ARGB8888 for a plane blended over another) registered as a KMS
/// framebuffer. Linear, CPU-only: the software renderer draws into it
/// directly.

#include <cstdint>

#include "marq/gfx/framebuffer.h"

namespace marq::gfx::kms {

class DumbBuffer {
public:
    /// Throws marq::Error with the failing ioctl and errno.
    DumbBuffer(int fd, int width, int height, std::uint32_t format);
    ~DumbBuffer();
    DumbBuffer(const DumbBuffer&) = delete;
    DumbBuffer& operator=(const DumbBuffer&) = delete;

    std::uint32_t framebufferId() const { return framebufferId_; }
    /// The whole buffer; stride from the driver's pitch.
    FramebufferView view() const { return view_; }

private:
    int fd_;
    std::uint32_t handle_ = 0;
    std::uint32_t framebufferId_ = 0;
    void* map_ = nullptr;
    std::uint64_t size_ = 0;
    FramebufferView view_;
};

}  // namespace marq::gfx::kms
