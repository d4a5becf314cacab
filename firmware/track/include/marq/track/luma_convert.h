#pragma once
/// \file
/// Luminance from packed RGB frames (RGB24, BGR24, RGB565) through lookup
/// tables, for cameras that deliver no YUV. GREY, NV12, YUV420 and YUYV need
/// none of this: their luminance is read in place (LumaView).

#include <array>
#include <cstdint>
#include <vector>

#include "marq/track/luma_view.h"

namespace marq::track {

enum class PackedRgb {
    Rgb24,   ///< bytes R, G, B per pixel (V4L2 RGB3)
    Bgr24,   ///< bytes B, G, R per pixel (V4L2 BGR3)
    Rgb565,  ///< 16-bit little-endian words rrrrrggggggbbbbb (V4L2 RGBP)
};

struct PackedRgbView {
    const std::uint8_t* pixels = nullptr;
    int width = 0;
    int height = 0;
    int stride = 0;  ///< bytes between rows
    PackedRgb format = PackedRgb::Rgb24;
};

/// Fills its own luminance plane with BT.601 luma,
/// Y = round(0.299 R + 0.587 G + 0.114 B) on 8-bit channels (RGB565's 5 and
/// 6 bits expanded by bit replication), exactly: the tables hold the products
/// in thousandths, so a pixel is three (RGB24) or two (RGB565) loads, adds
/// and one division by a constant. Integer only; the plane is allocated when
/// the frame size first grows, never per frame.
class LumaConverter {
public:
    LumaConverter();

    /// Converts the frame; the view stays valid until the next call. Throws
    /// marq::Error for a view that is empty or whose stride is too small.
    LumaView convert(const PackedRgbView& frame);

private:
    // Thousandths of a grey level; 255 * 1000 + 500 fits easily.
    std::array<std::uint32_t, 256> red_{}, green_{}, blue_{};
    std::array<std::uint32_t, 256> rgb565High_{}, rgb565Low_{};
    std::vector<std::uint8_t> plane_;
};

}  // namespace marq::track
