#include "paint/triangle.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace marq::gfx::raster {
namespace {

// Interpolants are stepped as Q32 in 64 bits: unit-range values keep 32
// fractional bits, so stepping across a 16k-pixel span loses nothing visible.
using Q32 = Fixed<32, std::int64_t>;
// Gradients beyond this (256 units per pixel, only on degenerate slivers)
// are clamped so that stepping across any span stays inside 64 bits.
constexpr double kMaxGradient = 1099511627776.0;  // 2^40 raw
// 1/w is normalized per triangle to r = w_min / w in (0, 1]; it is kept at or
// above 2^-14 so that the per-pixel reciprocal fits (w ratio up to 16384,
// beyond the near/far ratio of any scene).
constexpr std::int64_t kMinRelativeInverseW = std::int64_t{1} << 10;  // in Q24

enum Interpolant { kR = 0, kG, kB, kA, kU, kV, kInvW, kDepth, kCount };

struct Plane {
    std::int64_t atReference;  ///< value at the reference pixel's centre
    std::int64_t dx, dy;       ///< per pixel to the right, per row down
};

std::int64_t toQ32Clamped(double value) {
    return static_cast<std::int64_t>(
        std::llround(std::clamp(value * 4294967296.0, -kMaxGradient * 256, kMaxGradient * 256)));
}

// ceil(raw / 16) for Q4 values, exact for negatives too (>> floors).
constexpr std::int32_t ceilQ4(std::int32_t raw) { return (raw + 15) >> 4; }

// x (Q16) where edge a->b (a above b) crosses the row centre yc (Q4). Both
// triangles sharing an edge see the same endpoints in the same order, so they
// compute the same x and meet without gap or overlap.
std::int64_t edgeXAt(const RasterVertex& a, const RasterVertex& b, std::int32_t yc) {
    const std::int64_t dy = b.y.raw - a.y.raw;
    const std::int64_t dx = b.x.raw - a.x.raw;
    const std::int64_t num = (std::int64_t{yc} - a.y.raw) * dx * 4096;
    return std::int64_t{a.x.raw} * 4096 + num / dy;
}

// First pixel whose centre is at or right of x (Q16): ceil(x - 0.5).
std::int32_t firstPixelAt(std::int64_t xQ16) {
    return static_cast<std::int32_t>((xQ16 - 32768 + 65535) >> 16);
}

inline std::uint8_t channel(Argb argb, int shift) {
    return static_cast<std::uint8_t>((argb >> shift) & 0xFFU);
}

inline std::uint32_t texelAt(const Texture& texture, std::int64_t u, std::int64_t v) {
    // Q12 -> texel: floor(u * size), wrapped (GL_REPEAT; NEAREST). Powers of
    // two (the usual texture sizes) wrap with a mask instead of a division.
    const std::int64_t tx = (u * texture.width) >> 12;
    const std::int64_t ty = (v * texture.height) >> 12;
    const auto wrap = [](std::int64_t t, int size) {
        if ((size & (size - 1)) == 0) return static_cast<int>(t & (size - 1));
        const std::int64_t m = t % size;
        return static_cast<int>(m < 0 ? m + size : m);
    };
    return texture.texels[static_cast<std::size_t>(wrap(ty, texture.height)) * texture.width +
                          wrap(tx, texture.width)];
}

// (a * b + 127) / 255 without a division, exact for 8-bit inputs.
inline std::uint32_t mul255(std::uint32_t a, std::uint32_t b) {
    const std::uint32_t t = a * b + 128;
    return (t + (t >> 8)) >> 8;
}

}  // namespace

void drawTriangle(const FramebufferView& target, DepthBuffer& depth, const RasterVertex& a,
                  const RasterVertex& b, const RasterVertex& c, const TriangleState& state) {
    // Sorted by (y, x): the order every triangle sharing an edge agrees on.
    const RasterVertex* v[3] = {&a, &b, &c};
    const auto above = [](const RasterVertex* p, const RasterVertex* q) {
        return p->y.raw < q->y.raw || (p->y.raw == q->y.raw && p->x.raw < q->x.raw);
    };
    if (above(v[1], v[0])) std::swap(v[0], v[1]);
    if (above(v[2], v[1])) std::swap(v[1], v[2]);
    if (above(v[1], v[0])) std::swap(v[0], v[1]);
    const RasterVertex& top = *v[0];
    const RasterVertex& mid = *v[1];
    const RasterVertex& bottom = *v[2];

    const double x0 = top.x.toDouble(), y0 = top.y.toDouble();
    const double x1 = mid.x.toDouble() - x0, y1 = mid.y.toDouble() - y0;
    const double x2 = bottom.x.toDouble() - x0, y2 = bottom.y.toDouble() - y0;
    const double area = x1 * y2 - x2 * y1;
    if (area == 0.0) return;

    const int rowBegin = std::max(0, ceilQ4(top.y.raw - 8));
    const int rowEnd = std::min(target.height, ceilQ4(bottom.y.raw - 8));
    if (rowBegin >= rowEnd) return;

    // Perspective: interpolate A*r and r = w_min/w linearly on the screen and
    // divide per pixel.
    const std::int32_t wMin = std::max(1, std::min({top.w.raw, mid.w.raw, bottom.w.raw}));
    double values[3][kCount];
    for (int i = 0; i < 3; ++i) {
        const RasterVertex& p = *v[i];
        const std::int64_t rQ24 =
            std::max(kMinRelativeInverseW, (std::int64_t{wMin} << 24) / std::max(1, p.w.raw));
        const double r = static_cast<double>(rQ24) / 16777216.0;
        for (int k = 0; k < 4; ++k)
            values[i][k] = p.rgba[static_cast<std::size_t>(k)].toDouble() * r;
        values[i][kU] = p.u.toDouble() * r;
        values[i][kV] = p.v.toDouble() * r;
        values[i][kInvW] = r;
        values[i][kDepth] = p.depth.toDouble();
    }
    // The reference pixel is the one holding the top vertex, so the offsets
    // multiplied with the gradients stay as small as the triangle.
    const int refX = static_cast<int>(top.x.raw >> 4);
    const int refY = static_cast<int>(top.y.raw >> 4);
    const double offX = refX + 0.5 - x0;
    const double offY = refY + 0.5 - y0;
    Plane planes[kCount];
    for (int k = 0; k < kCount; ++k) {
        const double d1 = values[1][k] - values[0][k];
        const double d2 = values[2][k] - values[0][k];
        const double gx = (d1 * y2 - d2 * y1) / area;
        const double gy = (d2 * x1 - d1 * x2) / area;
        planes[k] = {toQ32Clamped(values[0][k] + gx * offX + gy * offY), toQ32Clamped(gx),
                     toQ32Clamped(gy)};
    }

    // The long edge top->bottom is on the left when the middle vertex is to
    // its right.
    const bool longEdgeLeft = area > 0;
    const Texture* texture =
        state.texture != nullptr && state.texture->width > 0 && state.texture->height > 0
            ? state.texture
            : nullptr;
    for (int row = rowBegin; row < rowEnd; ++row) {
        const std::int32_t yc = row * 16 + 8;
        const std::int64_t xLong = edgeXAt(top, bottom, yc);
        const std::int64_t xShort =
            yc < mid.y.raw ? edgeXAt(top, mid, yc) : edgeXAt(mid, bottom, yc);
        const std::int64_t xLeft = longEdgeLeft ? xLong : xShort;
        const std::int64_t xRight = longEdgeLeft ? xShort : xLong;
        const int colBegin = std::max(0, firstPixelAt(xLeft));
        const int colEnd = std::min(target.width, firstPixelAt(xRight));
        if (colBegin >= colEnd) continue;

        std::int64_t it[kCount];
        const std::int64_t dxPixels = colBegin - refX;
        const std::int64_t dyPixels = row - refY;
        for (int k = 0; k < kCount; ++k) {
            it[k] = planes[k].atReference + planes[k].dx * dxPixels + planes[k].dy * dyPixels;
        }
        Xrgb* out = &target.at(0, row);
        std::uint32_t* zrow = depth.row(row);
        for (int x = colBegin; x < colEnd; ++x) {
            const auto z = static_cast<std::uint32_t>(
                std::clamp<std::int64_t>(it[kDepth] >> 8, 0, DepthBuffer::kFar - 1));
            if (z < zrow[x]) {
                const std::int64_t r = std::max<std::int64_t>(it[kInvW] >> 8, 1);
                const std::int64_t inverse = (std::int64_t{1} << 48) / r;
                const auto attribute = [&](int k) { return ((it[k] >> 12) * inverse) >> 32; };
                const auto unit = [&](int k) {
                    return static_cast<std::uint32_t>(
                        std::clamp<std::int64_t>(attribute(k), 0, 4096));
                };
                // Colour in Q12 times an 8-bit texel: rounds as GL's
                // normalized multiply does.
                std::uint32_t rgba[4];
                for (int k = 0; k < 4; ++k) rgba[k] = (unit(k) * 255 + 2048) >> 12;
                if (texture != nullptr) {
                    const std::uint32_t texel = texelAt(*texture, attribute(kU), attribute(kV));
                    rgba[0] = mul255(rgba[0], channel(texel, 16));
                    rgba[1] = mul255(rgba[1], channel(texel, 8));
                    rgba[2] = mul255(rgba[2], channel(texel, 0));
                    rgba[3] = mul255(rgba[3], channel(texel, 24));
                }
                if (state.blend) {
                    const std::uint32_t alpha = rgba[3];
                    const Xrgb dst = out[x];
                    const auto mix = [&](std::uint32_t src, int shift) {
                        return mul255(src, alpha) + mul255((dst >> shift) & 0xFFU, 255 - alpha);
                    };
                    out[x] = (std::min(255U, mix(rgba[0], 16)) << 16) |
                             (std::min(255U, mix(rgba[1], 8)) << 8) |
                             std::min(255U, mix(rgba[2], 0));
                } else {
                    out[x] = (rgba[0] << 16) | (rgba[1] << 8) | rgba[2];
                }
                zrow[x] = z;
            }
            for (int k = 0; k < kCount; ++k) it[k] += planes[k].dx;
        }
    }
}

}  // namespace marq::gfx::raster
