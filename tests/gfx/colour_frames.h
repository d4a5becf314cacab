#pragma once
// Coloured test frames in every capture format: the upper half of the
// picture shows the eight 75 % colour bars (BT.601 limited range: white,
// yellow, cyan, green, magenta, red, blue, black), the lower half a byte
// pattern that runs through every value (also outside the limited range,
// so clamping shows). Every plane has `padding` extra bytes per row holding
// 0xEE, a value that must never reach the picture.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "marq/capture/frame.h"
#include "marq/gfx/framebuffer.h"

namespace marq::gfx::test {

/// Y, Cb, Cr of the 75 % colour bars (BT.601, 8-bit limited range).
inline constexpr std::array<std::array<std::uint8_t, 3>, 8> kBarsYCbCr = {{{180, 128, 128},
                                                                           {162, 44, 142},
                                                                           {131, 156, 44},
                                                                           {112, 72, 58},
                                                                           {84, 184, 198},
                                                                           {65, 100, 212},
                                                                           {35, 212, 114},
                                                                           {16, 128, 128}}};
/// The same bars in RGB (75 % of 255 = 191).
inline constexpr std::array<std::array<std::uint8_t, 3>, 8> kBarsRgb = {{{191, 191, 191},
                                                                         {191, 191, 0},
                                                                         {0, 191, 191},
                                                                         {0, 191, 0},
                                                                         {191, 0, 191},
                                                                         {191, 0, 0},
                                                                         {0, 0, 191},
                                                                         {0, 0, 0}}};

class ColourFrame {
public:
    ColourFrame(capture::PixelFormat format, int width, int height, int padding)
        : format_(format), width_(width), height_(height) {
        using capture::PixelFormat;
        const int cw = (width + 1) / 2;
        const int ch = (height + 1) / 2;
        switch (format) {
            case PixelFormat::Grey: allocate(0, width + padding, height); break;
            case PixelFormat::Nv12:
                allocate(0, width + padding, height);
                allocate(1, 2 * cw + padding, ch);
                break;
            case PixelFormat::Yuv420:
                allocate(0, width + padding, height);
                allocate(1, cw + padding, ch);
                allocate(2, cw + padding, ch);
                break;
            case PixelFormat::Yuyv: allocate(0, 4 * cw + padding, height); break;
            case PixelFormat::Rgb24:
            case PixelFormat::Bgr24: allocate(0, 3 * width + padding, height); break;
            case PixelFormat::Rgb565: allocate(0, 2 * width + padding, height); break;
        }
        fill();
    }

    capture::Frame frame() const {
        capture::Frame f;
        f.width = width_;
        f.height = height_;
        f.format = format_;
        for (std::size_t p = 0; p < 3; ++p) {
            if (planes_[p].empty()) continue;
            f.planes[p] = {planes_[p].data(), strides_[p],
                           p == 0 ? capture::bytesPerPixel(format_) : 1};
            f.planeCount = static_cast<int>(p) + 1;
        }
        return f;
    }

    int width() const { return width_; }
    int height() const { return height_; }

    /// The bytes of pixel (x, y): Y, Cb, Cr for the YUV formats (the chroma
    /// sample it shares), R, G, B for packed RGB (RGB565: the 5/6/5-bit
    /// values), Y for grey.
    std::array<int, 3> samples(int x, int y) const {
        using capture::PixelFormat;
        const auto at = [&](std::size_t p, int column, int row) -> int {
            return planes_[p][static_cast<std::size_t>(row) * strides_[p] + column];
        };
        switch (format_) {
            case PixelFormat::Grey: return {at(0, x, y), 0, 0};
            case PixelFormat::Nv12:
                return {at(0, x, y), at(1, 2 * (x / 2), y / 2), at(1, 2 * (x / 2) + 1, y / 2)};
            case PixelFormat::Yuv420:
                return {at(0, x, y), at(1, x / 2, y / 2), at(2, x / 2, y / 2)};
            case PixelFormat::Yuyv:
                return {at(0, 2 * x, y), at(0, 4 * (x / 2) + 1, y), at(0, 4 * (x / 2) + 3, y)};
            case PixelFormat::Rgb24:
                return {at(0, 3 * x, y), at(0, 3 * x + 1, y), at(0, 3 * x + 2, y)};
            case PixelFormat::Bgr24:
                return {at(0, 3 * x + 2, y), at(0, 3 * x + 1, y), at(0, 3 * x, y)};
            case PixelFormat::Rgb565: {
                const int v = at(0, 2 * x, y) | (at(0, 2 * x + 1, y) << 8);
                return {v >> 11, (v >> 5) & 0x3F, v & 0x1F};
            }
        }
        return {0, 0, 0};
    }

private:
    void allocate(std::size_t plane, int stride, int rows) {
        strides_[plane] = stride;
        planes_[plane].assign(static_cast<std::size_t>(stride) * rows, 0xEE);
    }

    int bar(int x) const { return x * 8 / width_; }

    // The lower half's pattern, different in every plane and byte.
    static std::uint8_t pattern(int x, int y, int salt) {
        return static_cast<std::uint8_t>((x * 37 + y * 101 + salt * 53 + (x * y) / 3) & 0xFF);
    }

    void set(std::size_t plane, int column, int row, std::uint8_t value) {
        planes_[plane][static_cast<std::size_t>(row) * strides_[plane] + column] = value;
    }

    void fill() {
        using capture::PixelFormat;
        const int half = height_ / 2;
        const int cw = (width_ + 1) / 2;
        const int ch = (height_ + 1) / 2;
        // Luma (and grey) per pixel; chroma per 2x2 block (4:2:0), pixel
        // pair (YUYV); the bars take their values from the block's first pixel.
        const auto luma = [&](int x, int y) {
            return y < half ? kBarsYCbCr[static_cast<std::size_t>(bar(x))][0] : pattern(x, y, 0);
        };
        const auto chroma = [&](int x, int y, int c) {
            return y < half ? kBarsYCbCr[static_cast<std::size_t>(bar(x))][c] : pattern(x, y, c);
        };
        switch (format_) {
            case PixelFormat::Grey:
                for (int y = 0; y < height_; ++y) {
                    for (int x = 0; x < width_; ++x) set(0, x, y, luma(x, y));
                }
                break;
            case PixelFormat::Nv12:
            case PixelFormat::Yuv420:
                for (int y = 0; y < height_; ++y) {
                    for (int x = 0; x < width_; ++x) set(0, x, y, luma(x, y));
                }
                for (int y = 0; y < ch; ++y) {
                    for (int x = 0; x < cw; ++x) {
                        const std::uint8_t cb = chroma(2 * x, 2 * y, 1);
                        const std::uint8_t cr = chroma(2 * x, 2 * y, 2);
                        if (format_ == PixelFormat::Nv12) {
                            set(1, 2 * x, y, cb);
                            set(1, 2 * x + 1, y, cr);
                        } else {
                            set(1, x, y, cb);
                            set(2, x, y, cr);
                        }
                    }
                }
                break;
            case PixelFormat::Yuyv:
                for (int y = 0; y < height_; ++y) {
                    for (int i = 0; i < cw; ++i) {
                        set(0, 4 * i, y, luma(2 * i, y));
                        set(0, 4 * i + 1, y, chroma(2 * i, y, 1));
                        // An odd width's last pair: its second Y is not shown.
                        set(0, 4 * i + 2, y, 2 * i + 1 < width_ ? luma(2 * i + 1, y) : 0xEE);
                        set(0, 4 * i + 3, y, chroma(2 * i, y, 2));
                    }
                }
                break;
            case PixelFormat::Rgb24:
            case PixelFormat::Bgr24:
                for (int y = 0; y < height_; ++y) {
                    for (int x = 0; x < width_; ++x) {
                        for (int c = 0; c < 3; ++c) {
                            const std::uint8_t v = y < half
                                                       ? kBarsRgb[static_cast<std::size_t>(bar(x))]
                                                                 [static_cast<std::size_t>(c)]
                                                       : pattern(x, y, c);
                            set(0, 3 * x + (format_ == PixelFormat::Rgb24 ? c : 2 - c), y, v);
                        }
                    }
                }
                break;
            case PixelFormat::Rgb565:
                for (int y = 0; y < height_; ++y) {
                    for (int x = 0; x < width_; ++x) {
                        const auto& b = kBarsRgb[static_cast<std::size_t>(bar(x))];
                        const int v = y < half
                                          ? ((b[0] >> 3) << 11) | ((b[1] >> 2) << 5) | (b[2] >> 3)
                                          : pattern(x, y, 0) | (pattern(x, y, 1) << 8);
                        set(0, 2 * x, y, static_cast<std::uint8_t>(v & 0xFF));
                        set(0, 2 * x + 1, y, static_cast<std::uint8_t>(v >> 8));
                    }
                }
                break;
        }
    }

    capture::PixelFormat format_;
    int width_, height_;
    std::array<std::vector<std::uint8_t>, 3> planes_;
    std::array<int, 3> strides_{};
};

}  // namespace marq::gfx::test
