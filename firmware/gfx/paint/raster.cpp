#include "paint/raster.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace marq::gfx::raster {
namespace {

// Clipping happens in floating point against a rectangle slightly larger than
// the picture, so that the integer coordinates Bresenham sees are always small
// (no overflow however far away the input was) and thick strokes whose centre
// line runs just outside the picture still show their inner half.
constexpr double kClipMargin = 2.0;
// Beyond this, rounding to int64 would be undefined; such points are dropped.
constexpr double kMaxCoordinate = 1e15;

enum : unsigned { kInside = 0, kLeft = 1, kRight = 2, kTop = 4, kBottom = 8 };

struct ClipRect {
    double xmin, ymin, xmax, ymax;
};

unsigned outcode(const ClipRect& r, double x, double y) {
    unsigned code = kInside;
    if (x < r.xmin) {
        code |= kLeft;
    } else if (x > r.xmax) {
        code |= kRight;
    }
    if (y < r.ymin) {
        code |= kTop;
    } else if (y > r.ymax) {
        code |= kBottom;
    }
    return code;
}

// Cohen–Sutherland. Returns false when no part of the segment is inside.
bool clipSegment(const ClipRect& r, double& x0, double& y0, double& x1, double& y1) {
    unsigned c0 = outcode(r, x0, y0);
    unsigned c1 = outcode(r, x1, y1);
    // Each pass moves one endpoint onto one edge, so four passes suffice for
    // exact arithmetic; the cap only guards against rounding surprises.
    for (int pass = 0; pass < 8; ++pass) {
        if ((c0 | c1) == 0) return true;
        if ((c0 & c1) != 0) return false;
        const unsigned out = c0 != 0 ? c0 : c1;
        double x = 0;
        double y = 0;
        if ((out & kBottom) != 0) {
            x = x0 + (x1 - x0) * (r.ymax - y0) / (y1 - y0);
            y = r.ymax;
        } else if ((out & kTop) != 0) {
            x = x0 + (x1 - x0) * (r.ymin - y0) / (y1 - y0);
            y = r.ymin;
        } else if ((out & kRight) != 0) {
            y = y0 + (y1 - y0) * (r.xmax - x0) / (x1 - x0);
            x = r.xmax;
        } else {
            y = y0 + (y1 - y0) * (r.xmin - x0) / (x1 - x0);
            x = r.xmin;
        }
        if (!std::isfinite(x) || !std::isfinite(y)) return false;
        if (out == c0) {
            x0 = x;
            y0 = y;
            c0 = outcode(r, x0, y0);
        } else {
            x1 = x;
            y1 = y;
            c1 = outcode(r, x1, y1);
        }
    }
    return false;
}

bool usable(const Vec2& p) {
    return std::isfinite(p.x()) && std::isfinite(p.y()) && std::abs(p.x()) < kMaxCoordinate &&
           std::abs(p.y()) < kMaxCoordinate;
}

}  // namespace

void plot(const FramebufferView& fb, int x, int y, Xrgb color) {
    if (x >= 0 && y >= 0 && x < fb.width && y < fb.height) fb.at(x, y) = color;
}

void fillRect(const FramebufferView& fb, int x, int y, int w, int h, Xrgb color) {
    if (w <= 0 || h <= 0) return;
    // 64-bit so that x + w cannot overflow for extreme inputs.
    const auto x0 = std::max<std::int64_t>(x, 0);
    const auto y0 = std::max<std::int64_t>(y, 0);
    const auto x1 = std::min<std::int64_t>(std::int64_t{x} + w, fb.width);
    const auto y1 = std::min<std::int64_t>(std::int64_t{y} + h, fb.height);
    if (x0 >= x1) return;
    for (auto yy = y0; yy < y1; ++yy) {
        Xrgb* row = &fb.at(0, static_cast<int>(yy));
        std::fill(row + x0, row + x1, color);
    }
}

void fillSquare(Canvas& canvas, const Vec2& centre, int size, Xrgb color) {
    if (size <= 0 || !usable(centre)) return;
    const std::int64_t cx = std::llround(centre.x());
    const std::int64_t cy = std::llround(centre.y());
    const std::int64_t half = (size - 1) / 2;
    // Anything further away than the picture size cannot touch it; this also
    // keeps the int conversion below in range.
    const std::int64_t limit = std::int64_t{std::max(canvas.width(), canvas.height())} + size;
    if (cx < -limit || cy < -limit || cx > limit || cy > limit) return;
    canvas.fillRect(static_cast<int>(cx - half), static_cast<int>(cy - half), size, size, color);
}

void drawLine(Canvas& canvas, const Vec2& a, const Vec2& b, Xrgb color, int thickness) {
    const int width = canvas.width();
    const int height = canvas.height();
    if (width <= 0 || height <= 0 || !usable(a) || !usable(b)) return;
    thickness = std::clamp(thickness, 1, 3);
    const ClipRect rect{-kClipMargin, -kClipMargin, width - 1 + kClipMargin,
                        height - 1 + kClipMargin};
    double fx0 = a.x();
    double fy0 = a.y();
    double fx1 = b.x();
    double fy1 = b.y();
    if (!clipSegment(rect, fx0, fy0, fx1, fy1)) return;

    int x0 = static_cast<int>(std::lround(fx0));
    int y0 = static_cast<int>(std::lround(fy0));
    const int x1 = static_cast<int>(std::lround(fx1));
    const int y1 = static_cast<int>(std::lround(fy1));

    const int dx = std::abs(x1 - x0);
    const int dy = -std::abs(y1 - y0);
    const int sx = x0 < x1 ? 1 : -1;
    const int sy = y0 < y1 ? 1 : -1;
    // The brush spans the minor axis so a 2 px line is 2 px wide whatever its
    // direction (a square brush would make diagonals look bolder).
    const bool xMajor = dx >= -dy;
    const int lo = -(thickness - 1) / 2;
    const int hi = thickness / 2;
    int err = dx + dy;
    for (;;) {
        // One rectangle per step: the brush across the minor axis.
        if (xMajor) {
            canvas.fillRect(x0, y0 + lo, 1, hi - lo + 1, color);
        } else {
            canvas.fillRect(x0 + lo, y0, hi - lo + 1, 1, color);
        }
        if (x0 == x1 && y0 == y1) break;
        const int e2 = 2 * err;
        if (e2 >= dy) {
            err += dy;
            x0 += sx;
        }
        if (e2 <= dx) {
            err += dx;
            y0 += sy;
        }
    }
}

void drawClosedPolygon(Canvas& canvas, const Vec2* points, int count, Xrgb color, int thickness) {
    for (int i = 0; i < count; ++i) {
        drawLine(canvas, points[i], points[(i + 1) % count], color, thickness);
    }
}

void fillSquare(const FramebufferView& fb, const Vec2& centre, int size, Xrgb color) {
    FramebufferCanvas canvas(fb);
    fillSquare(canvas, centre, size, color);
}

void drawLine(const FramebufferView& fb, const Vec2& a, const Vec2& b, Xrgb color, int thickness) {
    FramebufferCanvas canvas(fb);
    drawLine(canvas, a, b, color, thickness);
}

void drawClosedPolygon(const FramebufferView& fb, const Vec2* points, int count, Xrgb color,
                       int thickness) {
    FramebufferCanvas canvas(fb);
    drawClosedPolygon(canvas, points, count, color, thickness);
}

}  // namespace marq::gfx::raster

namespace marq::gfx {

void FramebufferCanvas::fillRect(int x, int y, int w, int h, Xrgb color) {
    raster::fillRect(target_, x, y, w, h, color);
}

}  // namespace marq::gfx
