#pragma once
/// \file
/// A captured frame: a non-owning view of planes that live in the source's
/// memory (a mapped file, a driver buffer). No pixel is copied to make one.
///
/// The YUV and grey formats carry a luminance plane the tracker reads in
/// place. The packed RGB formats (cameras without YUV: vimc, cheap sensors,
/// LCD-oriented bridges) carry only the packed pixels; their luminance is
/// made by one table pass at the capture-to-track boundary (app::FrameLuma).

#include <array>
#include <cstdint>
#include <string_view>

namespace marq::capture {

enum class PixelFormat {
    Grey,    ///< one 8-bit luminance plane
    Yuv420,  ///< I420: Y plane, then Cb and Cr planes at half resolution
    Nv12,    ///< Y plane, then one interleaved CbCr plane at half resolution
    Yuyv,    ///< packed 4:2:2, Y0 Cb Y1 Cr: luminance is every second byte
    Rgb24,   ///< packed bytes R, G, B (V4L2 RGB3; libcamera/DRM BGR888)
    Bgr24,   ///< packed bytes B, G, R (V4L2 BGR3; libcamera/DRM RGB888)
    Rgb565,  ///< packed little-endian 16-bit rrrrrggggggbbbbb (V4L2 RGBP; DRM RGB565)
};

/// Every format, in the order the names are listed in messages.
inline constexpr PixelFormat kAllPixelFormats[] = {
    PixelFormat::Grey,  PixelFormat::Yuv420, PixelFormat::Nv12,  PixelFormat::Yuyv,
    PixelFormat::Rgb24, PixelFormat::Bgr24,  PixelFormat::Rgb565};

/// Parses "grey", "yuv420", "nv12", "yuyv", "rgb24", "bgr24", "rgb565";
/// throws marq::Error naming the known formats otherwise.
PixelFormat parsePixelFormat(std::string_view name);

std::string_view pixelFormatName(PixelFormat format);

/// True for Rgb24, Bgr24 and Rgb565: planes[0] holds packed pixels, not
/// luminance.
constexpr bool isPackedRgb(PixelFormat format) {
    return format == PixelFormat::Rgb24 || format == PixelFormat::Bgr24 ||
           format == PixelFormat::Rgb565;
}

/// Bytes from one pixel to the next in planes[0] (1 for the planar formats).
constexpr int bytesPerPixel(PixelFormat format) {
    switch (format) {
        case PixelFormat::Yuyv:
        case PixelFormat::Rgb565: return 2;
        case PixelFormat::Rgb24:
        case PixelFormat::Bgr24: return 3;
        case PixelFormat::Grey:
        case PixelFormat::Yuv420:
        case PixelFormat::Nv12: return 1;
    }
    return 1;
}

struct Plane {
    const std::uint8_t* data = nullptr;
    int stride = 0;     ///< bytes from one row to the next
    int pixelStep = 1;  ///< bytes from one sample to the next (2 for YUYV luminance, 3/2 for RGB)
    int dmabufFd = -1;  ///< exported buffer (VIDIOC_EXPBUF) or -1; owned by the source
    std::uint32_t dmabufOffset = 0;  ///< where this plane starts inside dmabufFd
};

/// The description of one frame. Sources hand frames out through FrameRef
/// (frame_pool.h), which keeps the buffer alive while anyone holds it.
struct Frame {
    std::uint64_t sequence = 0;  ///< 0-based index in the stream
    /// The capture's own count for the frame, with a gap wherever frames
    /// were lost before the consumer (V4L2: v4l2_buffer.sequence, continued
    /// across reconnects); -1 for sources that lose nothing (files).
    std::int64_t captureSequence = -1;
    std::int64_t timestampNs = 0;  ///< presentation time from stream start
    std::int64_t dequeuedNs = 0;   ///< monotonicNs() when the source got it (live sources)
    int width = 0;
    int height = 0;
    PixelFormat format = PixelFormat::Grey;
    /// planes[0] is luminance, except for the packed RGB formats
    /// (isPackedRgb), where it is the one plane of packed pixels.
    std::array<Plane, 3> planes{};
    int planeCount = 0;

    /// The luminance plane; meaningful only when !isPackedRgb(format).
    const Plane& luma() const { return planes[0]; }
};

}  // namespace marq::capture
