#pragma once
/// \file
/// The video background on the CPU, written straight into the target (a
/// memory picture or a mapped scanout buffer): one pass over the frame's own
/// planes, no intermediate copy, nothing allocated.
///
/// Colour is BT.601 with limited ("studio") range, what V4L2 webcams and
/// y4m files default to (capture::Frame carries no colorspace):
///
///     R = 1.164384 (Y - 16)                      + 1.596027 (Cr - 128)
///     G = 1.164384 (Y - 16) - 0.391762 (Cb - 128) - 0.812968 (Cr - 128)
///     B = 1.164384 (Y - 16) + 2.017232 (Cb - 128)
///
/// (255/219 for Y, 255/112 (1 - Kr), ... with Kr = 0.299, Kb = 0.114), each
/// channel clamped to [0, 255]. The coefficients are Q13 integers (value x
/// 8192, rounded); a channel is (sum + 4096) >> 13, within 1 of the
/// real-valued result rounded, and every term stays below 2^24, so the GLES2
/// shader (egl/shaders.h) repeats the same integer arithmetic exactly in
/// highp float. Chroma is sampled nearest (pixel x, y takes chroma x/2, y/2;
/// YUYV's pixel pair shares its Cb and Cr).

#include <algorithm>
#include <cstdint>

#include "marq/capture/frame.h"
#include "marq/gfx/framebuffer.h"

namespace marq::gfx::raster {

/// The BT.601 limited-range matrix above in Q13.
struct Bt601Q13 {
    static constexpr int kShift = 13;
    static constexpr int kHalf = 1 << (kShift - 1);
    static constexpr int kY = 9539;       ///< 1.164384 x 8192
    static constexpr int kCrToR = 13075;  ///< 1.596027 x 8192
    static constexpr int kCbToG = 3209;   ///< 0.391762 x 8192
    static constexpr int kCrToG = 6660;   ///< 0.812968 x 8192
    static constexpr int kCbToB = 16525;  ///< 2.017232 x 8192
};

/// One pixel of the conversion every backend uses (the CPU loops inline the
/// same expression; tests compare against it).
constexpr Xrgb ycbcrToXrgb(int y, int cb, int cr) {
    using M = Bt601Q13;
    const int luma = M::kY * (y - 16) + M::kHalf;
    const int r = (luma + M::kCrToR * (cr - 128)) >> M::kShift;
    const int g = (luma - M::kCbToG * (cb - 128) - M::kCrToG * (cr - 128)) >> M::kShift;
    const int b = (luma + M::kCbToB * (cb - 128)) >> M::kShift;
    return (static_cast<Xrgb>(std::clamp(r, 0, 255)) << 16) |
           (static_cast<Xrgb>(std::clamp(g, 0, 255)) << 8) |
           static_cast<Xrgb>(std::clamp(b, 0, 255));
}

/// RGB565 (rrrrrggggggbbbbb) to XRGB, each channel round(c x 255 / max), as
/// GL converts a 5_6_5 texel.
constexpr Xrgb rgb565ToXrgb(std::uint16_t pixel) {
    const Xrgb r = ((pixel >> 11) * 527U + 23U) >> 6;
    const Xrgb g = (((pixel >> 5) & 0x3FU) * 259U + 33U) >> 6;
    const Xrgb b = ((pixel & 0x1FU) * 527U + 23U) >> 6;
    return (r << 16) | (g << 8) | b;
}

/// The video background in colour from the frame's own format: NV12, I420
/// and YUYV through the BT.601 matrix above, packed RGB24/BGR24/RGB565 as
/// they are, grey as grey (its bytes, not range-expanded: V4L2's GREY is
/// full range). Throws marq::Error as checkVideoFrame.
void drawVideo(const FramebufferView& target, const capture::Frame& frame);

/// The frame's luminance as grey XRGB (any stride, YUYV's every second
/// byte). Throws marq::Error when the frame's size differs from the
/// target's or its luminance plane is missing or narrower than the width
/// (packed RGB has none).
void drawLumaAsGray(const FramebufferView& target, const capture::Frame& frame);

/// The checks drawVideo makes, for backends that draw the video elsewhere
/// (GL textures): the size, and every plane the format needs present with a
/// stride that holds a row (NV12's CbCr plane 2 x ceil(width / 2) bytes,
/// I420's Cb and Cr ceil(width / 2), YUYV 4 x ceil(width / 2), packed RGB
/// 3 or 2 bytes a pixel).
void checkVideoFrame(const capture::Frame& frame, int width, int height);

}  // namespace marq::gfx::raster
