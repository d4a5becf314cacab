#pragma once
/// \file
/// A captured frame: a non-owning view of planes that live in the source's
/// memory (a mapped file, a driver buffer). No pixel is copied to make one.

#include <array>
#include <cstdint>
#include <string_view>

namespace marq::capture {

enum class PixelFormat {
    Grey,    ///< one 8-bit luminance plane
    Yuv420,  ///< I420: Y plane, then Cb and Cr planes at half resolution
    Nv12,    ///< Y plane, then one interleaved CbCr plane at half resolution
    Yuyv,    ///< packed 4:2:2, Y0 Cb Y1 Cr: luminance is every second byte
};

/// Parses "grey", "yuv420", "nv12", "yuyv"; throws marq::Error otherwise.
PixelFormat parsePixelFormat(std::string_view name);

std::string_view pixelFormatName(PixelFormat format);

struct Plane {
    const std::uint8_t* data = nullptr;
    int stride = 0;                  ///< bytes from one row to the next
    int pixelStep = 1;               ///< bytes from one sample to the next (2 for YUYV luminance)
    int dmabufFd = -1;               ///< exported buffer (VIDIOC_EXPBUF) or -1; owned by the source
    std::uint32_t dmabufOffset = 0;  ///< where this plane starts inside dmabufFd
};

/// The description of one frame. Sources hand frames out through FrameRef
/// (frame_pool.h), which keeps the buffer alive while anyone holds it.
struct Frame {
    std::uint64_t sequence = 0;    ///< 0-based index in the stream
    std::int64_t timestampNs = 0;  ///< presentation time from stream start
    std::int64_t dequeuedNs = 0;   ///< monotonicNs() when the source got it (live sources)
    int width = 0;
    int height = 0;
    PixelFormat format = PixelFormat::Grey;
    std::array<Plane, 3> planes{};  ///< planes[0] is always luminance
    int planeCount = 0;

    const Plane& luma() const { return planes[0]; }
};

}  // namespace marq::capture
