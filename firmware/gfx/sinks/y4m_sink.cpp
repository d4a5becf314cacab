#include "y4m_sink.h"

#include <algorithm>
#include <string>

#include "marq/base/error.h"

namespace marq::gfx {
namespace {

// BT.601 full range (JFIF) in 16.16 fixed point. Each row of coefficients
// sums exactly to 65536 (luma) or 0 (chroma), so white and greys map to
// Y = grey, U = V = 128 without rounding drift.
constexpr int kYr = 19595, kYg = 38470, kYb = 7471;
constexpr int kUr = -11059, kUg = -21709, kUb = 32768;
constexpr int kVr = 32768, kVg = -27439, kVb = -5329;
constexpr int kShift = 16;
constexpr int kHalf = 1 << (kShift - 1);
constexpr int kChromaOffset = 128 << kShift;

struct Rgb {
    int r, g, b;
};

Rgb unpack(Xrgb p) {
    return {static_cast<int>((p >> 16) & 0xFF), static_cast<int>((p >> 8) & 0xFF),
            static_cast<int>(p & 0xFF)};
}

std::uint8_t clampByte(int v) { return static_cast<std::uint8_t>(std::clamp(v, 0, 255)); }

}  // namespace

void xrgbToI420(const FramebufferView& picture, std::uint8_t* y, std::uint8_t* u, std::uint8_t* v) {
    const int w = picture.width;
    const int h = picture.height;
    const int cw = (w + 1) / 2;
    for (int row = 0; row < h; ++row) {
        const Xrgb* src = &picture.at(0, row);
        std::uint8_t* dst = y + static_cast<std::ptrdiff_t>(row) * w;
        for (int x = 0; x < w; ++x) {
            const Rgb c = unpack(src[x]);
            dst[x] = clampByte((kYr * c.r + kYg * c.g + kYb * c.b + kHalf) >> kShift);
        }
    }
    for (int cy = 0; cy < (h + 1) / 2; ++cy) {
        const int y0 = 2 * cy;
        const int rows = std::min(2, h - y0);
        for (int cx = 0; cx < cw; ++cx) {
            const int x0 = 2 * cx;
            const int cols = std::min(2, w - x0);
            // Chroma of the block is computed from the summed unshifted
            // per-pixel values and rounded once, so averaging adds no bias.
            // Every per-pixel value is >= 0 thanks to the +128 offset, which
            // keeps the integer division a rounding one.
            int sumU = 0;
            int sumV = 0;
            for (int dy = 0; dy < rows; ++dy) {
                for (int dx = 0; dx < cols; ++dx) {
                    const Rgb c = unpack(picture.at(x0 + dx, y0 + dy));
                    sumU += kUr * c.r + kUg * c.g + kUb * c.b + kChromaOffset;
                    sumV += kVr * c.r + kVg * c.g + kVb * c.b + kChromaOffset;
                }
            }
            const int n = rows * cols;
            const std::ptrdiff_t i = static_cast<std::ptrdiff_t>(cy) * cw + cx;
            u[i] = clampByte((sumU + n * kHalf) / (n << kShift));
            v[i] = clampByte((sumV + n * kHalf) / (n << kShift));
        }
    }
}

Y4mSink::Y4mSink(const std::filesystem::path& file, int width, int height, int fpsNumerator,
                 int fpsDenominator)
    : width_(width),
      height_(height),
      chromaWidth_((width + 1) / 2),
      chromaHeight_((height + 1) / 2),
      // The planes are allocated once here; write() only fills them.
      y_(static_cast<std::size_t>(width) * height),
      u_(static_cast<std::size_t>(chromaWidth_) * chromaHeight_),
      v_(u_.size()),
      writer_(file, width, height, capture::PixelFormat::Yuv420, fpsNumerator, fpsDenominator) {}

void Y4mSink::write(const FramebufferView& picture) {
    if (closed_) throw Error("y4m sink: write after close");
    if (picture.width != width_ || picture.height != height_) {
        throw Error("y4m sink: picture is " + std::to_string(picture.width) + "x" +
                    std::to_string(picture.height) + ", video is " + std::to_string(width_) + "x" +
                    std::to_string(height_));
    }
    xrgbToI420(picture, y_.data(), u_.data(), v_.data());
    capture::Frame frame;
    frame.sequence = writer_.framesWritten();
    frame.width = width_;
    frame.height = height_;
    frame.format = capture::PixelFormat::Yuv420;
    frame.planes = {capture::Plane{y_.data(), width_}, capture::Plane{u_.data(), chromaWidth_},
                    capture::Plane{v_.data(), chromaWidth_}};
    frame.planeCount = 3;
    writer_.write(frame);
}

void Y4mSink::close() {
    if (closed_) return;
    closed_ = true;
    writer_.close();
}

}  // namespace marq::gfx
