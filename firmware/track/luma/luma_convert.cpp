// Packed RGB to luminance. Hot path: integer only (compiled with
// -mgeneral-regs-only by lint_track_fixed_point_without_float).

#include "marq/track/luma_convert.h"

#include <string>

#include "marq/base/error.h"

namespace marq::track {
namespace {

// BT.601 weights in thousandths: they sum to 1000, so grey stays grey.
constexpr std::uint32_t kRed = 299, kGreen = 587, kBlue = 114;

constexpr std::uint32_t expand5(std::uint32_t v) { return (v << 3) | (v >> 2); }

std::uint8_t lumaOf(std::uint32_t thousandths) {
    return static_cast<std::uint8_t>((thousandths + 500) / 1000);
}

}  // namespace

LumaConverter::LumaConverter() {
    for (std::uint32_t v = 0; v < 256; ++v) {
        red_[v] = kRed * v;
        green_[v] = kGreen * v;
        blue_[v] = kBlue * v;
        // The high byte holds R (5 bits) and G's top 3 bits, the low byte G's
        // low 3 bits and B (5 bits). G's 6 bits expand to (g << 2) | (g >> 4):
        // the replicated part comes from the top bits only, so the expansion
        // splits into a high-byte term and a low-byte term and the luma into
        // one table per byte.
        const std::uint32_t r5 = v >> 3, gTop = v & 7;
        rgb565High_[v] = kRed * expand5(r5) + kGreen * ((gTop << 5) | (gTop >> 1));
        const std::uint32_t gLow = v >> 5, b5 = v & 31;
        rgb565Low_[v] = kGreen * (gLow << 2) + kBlue * expand5(b5);
    }
}

LumaView LumaConverter::convert(const PackedRgbView& frame) {
    const int bytesPerPixel = frame.format == PackedRgb::Rgb565 ? 2 : 3;
    if (frame.pixels == nullptr || frame.width < 1 || frame.height < 1 ||
        frame.stride < frame.width * bytesPerPixel) {
        throw Error("invalid packed RGB view " + std::to_string(frame.width) + "x" +
                    std::to_string(frame.height) + " stride " + std::to_string(frame.stride));
    }
    const auto size =
        static_cast<std::size_t>(frame.width) * static_cast<std::size_t>(frame.height);
    if (plane_.size() < size) plane_.resize(size);
    std::uint8_t* out = plane_.data();
    for (int y = 0; y < frame.height; ++y) {
        const std::uint8_t* in = frame.pixels + static_cast<std::ptrdiff_t>(y) * frame.stride;
        std::uint8_t* row = out + static_cast<std::ptrdiff_t>(y) * frame.width;
        switch (frame.format) {
            case PackedRgb::Rgb24:
                for (int x = 0; x < frame.width; ++x, in += 3)
                    row[x] = lumaOf(red_[in[0]] + green_[in[1]] + blue_[in[2]]);
                break;
            case PackedRgb::Bgr24:
                for (int x = 0; x < frame.width; ++x, in += 3)
                    row[x] = lumaOf(blue_[in[0]] + green_[in[1]] + red_[in[2]]);
                break;
            case PackedRgb::Rgb565:
                for (int x = 0; x < frame.width; ++x, in += 2)
                    row[x] = lumaOf(rgb565Low_[in[0]] + rgb565High_[in[1]]);
                break;
        }
    }
    return {out, frame.width, frame.height, frame.width, 1};
}

}  // namespace marq::track
