#include "paint/video.h"

#include <cstddef>
#include <cstdint>
#include <string>

#include "marq/base/error.h"

namespace marq::gfx::raster {
namespace {

using capture::PixelFormat;
using M = Bt601Q13;

std::string frameName(const capture::Frame& frame) {
    return "video frame " + std::to_string(frame.sequence) + " (" +
           std::string(capture::pixelFormatName(frame.format)) + ")";
}

void checkPlane(const capture::Frame& frame, int index, const char* what, int minStride) {
    const capture::Plane& plane = frame.planes[static_cast<std::size_t>(index)];
    if (plane.data == nullptr) {
        throw Error(frameName(frame) + " has no " + what + " plane (planes[" +
                    std::to_string(index) + "])");
    }
    if (plane.stride < minStride) {
        throw Error(frameName(frame) + ": the " + what + " plane's stride (" +
                    std::to_string(plane.stride) + ") is below the " + std::to_string(minStride) +
                    " bytes of a row of width " + std::to_string(frame.width));
    }
}

void checkSize(const capture::Frame& frame, int width, int height) {
    if (frame.width != width || frame.height != height) {
        throw Error("video is " + std::to_string(frame.width) + "x" + std::to_string(frame.height) +
                    ", compositor is " + std::to_string(width) + "x" + std::to_string(height));
    }
}

void checkLuma(const capture::Frame& frame) {
    const capture::Plane& luma = frame.luma();
    if (capture::isPackedRgb(frame.format) || luma.data == nullptr || luma.pixelStep < 1 ||
        luma.stride < frame.width * luma.pixelStep) {
        throw Error("video frame " + std::to_string(frame.sequence) +
                    " has no luminance plane or a stride (" + std::to_string(luma.stride) +
                    ") below its width (" + std::to_string(frame.width) + ")");
    }
}

// The per-pixel work of the YUV formats, split so that the chroma half is
// computed once per pixel pair (and row pair for 4:2:0). Plain int maths on
// locals: GCC's -O3 turns the loops below into vector code (this file is
// compiled with -O3, firmware/gfx/CMakeLists.txt).
struct ChromaTerms {
    int r, g, b;  ///< Q13, the rounding half included
};

inline ChromaTerms chromaTerms(int cb, int cr) {
    cb -= 128;
    cr -= 128;
    return {M::kCrToR * cr + M::kHalf, M::kHalf - M::kCbToG * cb - M::kCrToG * cr,
            M::kCbToB * cb + M::kHalf};
}

inline Xrgb yuvPixel(int y, const ChromaTerms& c) {
    const int luma = M::kY * (y - 16);
    const int r = std::min(std::max((luma + c.r) >> M::kShift, 0), 255);
    const int g = std::min(std::max((luma + c.g) >> M::kShift, 0), 255);
    const int b = std::min(std::max((luma + c.b) >> M::kShift, 0), 255);
    return (static_cast<Xrgb>(r) << 16) | (static_cast<Xrgb>(g) << 8) | static_cast<Xrgb>(b);
}

/// One or two luma rows of a 4:2:0 frame and the chroma row they share.
/// NV12 (kInterleaved): cb points at the CbCr plane's row, cr is unused.
template <bool kTwoRows, bool kInterleaved>
void yuv420Rows(const std::uint8_t* __restrict y0, const std::uint8_t* __restrict y1,
                const std::uint8_t* __restrict cb, const std::uint8_t* __restrict cr,
                Xrgb* __restrict d0, Xrgb* __restrict d1, int width) {
    const int pairs = width / 2;
    for (int i = 0; i < pairs; ++i) {
        const ChromaTerms c =
            kInterleaved ? chromaTerms(cb[2 * i], cb[2 * i + 1]) : chromaTerms(cb[i], cr[i]);
        d0[2 * i] = yuvPixel(y0[2 * i], c);
        d0[2 * i + 1] = yuvPixel(y0[2 * i + 1], c);
        if constexpr (kTwoRows) {
            d1[2 * i] = yuvPixel(y1[2 * i], c);
            d1[2 * i + 1] = yuvPixel(y1[2 * i + 1], c);
        }
    }
    if (width % 2 != 0) {
        const ChromaTerms c = kInterleaved ? chromaTerms(cb[2 * pairs], cb[2 * pairs + 1])
                                           : chromaTerms(cb[pairs], cr[pairs]);
        d0[width - 1] = yuvPixel(y0[width - 1], c);
        if constexpr (kTwoRows) d1[width - 1] = yuvPixel(y1[width - 1], c);
    }
}

template <bool kInterleaved>
void drawYuv420(const FramebufferView& target, const capture::Frame& frame) {
    const capture::Plane& luma = frame.planes[0];
    const capture::Plane& cb = frame.planes[1];
    const capture::Plane& cr = frame.planes[2];
    const std::uint8_t* crRow = nullptr;
    const int width = target.width;
    const int height = target.height;
    const int lumaStride = luma.stride;
    int y = 0;
    for (; y + 1 < height; y += 2) {
        const std::uint8_t* y0 = luma.data + static_cast<std::ptrdiff_t>(y) * lumaStride;
        const std::uint8_t* cbRow = cb.data + static_cast<std::ptrdiff_t>(y / 2) * cb.stride;
        if constexpr (!kInterleaved)
            crRow = cr.data + static_cast<std::ptrdiff_t>(y / 2) * cr.stride;
        yuv420Rows<true, kInterleaved>(y0, y0 + lumaStride, cbRow, crRow, &target.at(0, y),
                                       &target.at(0, y + 1), width);
    }
    if (y < height) {
        const std::uint8_t* cbRow = cb.data + static_cast<std::ptrdiff_t>(y / 2) * cb.stride;
        if constexpr (!kInterleaved)
            crRow = cr.data + static_cast<std::ptrdiff_t>(y / 2) * cr.stride;
        yuv420Rows<false, kInterleaved>(luma.data + static_cast<std::ptrdiff_t>(y) * lumaStride,
                                        nullptr, cbRow, crRow, &target.at(0, y), nullptr, width);
    }
}

void drawYuyv(const FramebufferView& target, const capture::Frame& frame) {
    const capture::Plane& packed = frame.planes[0];
    const int width = target.width;
    const int height = target.height;
    const int pairs = (width + 1) / 2;  // an odd width's last pair has an unused Y1
    for (int y = 0; y < height; ++y) {
        const std::uint8_t* __restrict p =
            packed.data + static_cast<std::ptrdiff_t>(y) * packed.stride;
        Xrgb* __restrict dst = &target.at(0, y);
        for (int i = 0; i < width / 2; ++i) {
            const ChromaTerms c = chromaTerms(p[4 * i + 1], p[4 * i + 3]);
            dst[2 * i] = yuvPixel(p[4 * i], c);
            dst[2 * i + 1] = yuvPixel(p[4 * i + 2], c);
        }
        if (width % 2 != 0) {
            const int i = pairs - 1;
            dst[width - 1] = yuvPixel(p[4 * i], chromaTerms(p[4 * i + 1], p[4 * i + 3]));
        }
    }
}

/// RGB24 (kRedFirst) or BGR24.
template <bool kRedFirst>
void drawPacked24(const FramebufferView& target, const capture::Frame& frame) {
    const capture::Plane& packed = frame.planes[0];
    const int width = target.width;
    const int height = target.height;
    constexpr int kR = kRedFirst ? 0 : 2;
    constexpr int kB = kRedFirst ? 2 : 0;
    for (int y = 0; y < height; ++y) {
        const std::uint8_t* __restrict p =
            packed.data + static_cast<std::ptrdiff_t>(y) * packed.stride;
        Xrgb* __restrict dst = &target.at(0, y);
        for (int x = 0; x < width; ++x) {
            dst[x] = (Xrgb{p[3 * x + kR]} << 16) | (Xrgb{p[3 * x + 1]} << 8) | Xrgb{p[3 * x + kB]};
        }
    }
}

void drawRgb565(const FramebufferView& target, const capture::Frame& frame) {
    const capture::Plane& packed = frame.planes[0];
    const int width = target.width;
    const int height = target.height;
    for (int y = 0; y < height; ++y) {
        const std::uint8_t* __restrict p =
            packed.data + static_cast<std::ptrdiff_t>(y) * packed.stride;
        Xrgb* __restrict dst = &target.at(0, y);
        for (int x = 0; x < width; ++x) {
            dst[x] = rgb565ToXrgb(static_cast<std::uint16_t>(p[2 * x] | (p[2 * x + 1] << 8)));
        }
    }
}

void drawGray(const FramebufferView& target, const capture::Frame& frame) {
    const capture::Plane& luma = frame.luma();
    const int step = luma.pixelStep;
    // Locals, not target's fields: a pixel store could alias an int field
    // and the loops would not vectorize.
    const int width = target.width;
    const int height = target.height;
    for (int y = 0; y < height; ++y) {
        // Restrict: the rows never overlap, which lets the compiler turn
        // the loop into vector code.
        const std::uint8_t* __restrict src =
            luma.data + static_cast<std::ptrdiff_t>(y) * luma.stride;
        Xrgb* __restrict dst = &target.at(0, y);
        if (step == 1) {
            for (int x = 0; x < width; ++x) dst[x] = Xrgb{src[x]} * 0x010101U;
        } else {
            for (int x = 0; x < width; ++x) dst[x] = Xrgb{src[x * step]} * 0x010101U;
        }
    }
}

}  // namespace

void checkVideoFrame(const capture::Frame& frame, int width, int height) {
    checkSize(frame, width, height);
    const int chromaWidth = (frame.width + 1) / 2;
    const int step = frame.planes[0].pixelStep;
    const int expectedStep = capture::bytesPerPixel(frame.format);
    // Grey's luma may be any view (a pixel step of 2 into YUYV memory); the
    // other formats' layout is the format's.
    if (frame.format != PixelFormat::Grey && step != expectedStep) {
        throw Error(frameName(frame) + ": planes[0] has a pixel step of " + std::to_string(step) +
                    ", the format's is " + std::to_string(expectedStep));
    }
    switch (frame.format) {
        case PixelFormat::Grey: checkLuma(frame); break;
        case PixelFormat::Nv12:
            checkPlane(frame, 0, "luminance", frame.width);
            checkPlane(frame, 1, "CbCr", 2 * chromaWidth);
            break;
        case PixelFormat::Yuv420:
            checkPlane(frame, 0, "luminance", frame.width);
            checkPlane(frame, 1, "Cb", chromaWidth);
            checkPlane(frame, 2, "Cr", chromaWidth);
            break;
        case PixelFormat::Yuyv: checkPlane(frame, 0, "YUYV", 4 * chromaWidth); break;
        case PixelFormat::Rgb24:
        case PixelFormat::Bgr24:
        case PixelFormat::Rgb565:
            checkPlane(frame, 0, "packed RGB", frame.width * expectedStep);
            break;
    }
}

void drawVideo(const FramebufferView& target, const capture::Frame& frame) {
    checkVideoFrame(frame, target.width, target.height);
    switch (frame.format) {
        case PixelFormat::Grey: drawGray(target, frame); break;
        case PixelFormat::Nv12: drawYuv420<true>(target, frame); break;
        case PixelFormat::Yuv420: drawYuv420<false>(target, frame); break;
        case PixelFormat::Yuyv: drawYuyv(target, frame); break;
        case PixelFormat::Rgb24: drawPacked24<true>(target, frame); break;
        case PixelFormat::Bgr24: drawPacked24<false>(target, frame); break;
        case PixelFormat::Rgb565: drawRgb565(target, frame); break;
    }
}

void drawLumaAsGray(const FramebufferView& target, const capture::Frame& frame) {
    checkSize(frame, target.width, target.height);
    checkLuma(frame);
    drawGray(target, frame);
}

}  // namespace marq::gfx::raster
