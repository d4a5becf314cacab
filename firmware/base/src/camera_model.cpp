#include "marq/base/camera_model.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "marq/base/error.h"

namespace marq {
namespace {

// Matches OpenCV's projectPoints: points closer than this are treated as
// being on the camera plane, where the projection is undefined.
constexpr double kMinDepth = 1e-9;

// The fixed-point inverse converges linearly; these bounds make the round trip
// exact to ~1e-12 for real lenses while bounding the cost for points beyond the
// region where the polynomial is invertible.
constexpr int kMaxUndistortIterations = 50;
constexpr double kUndistortTolerance = 1e-12;

}  // namespace

bool CameraModel::hasDistortion() const {
    return std::any_of(distortion.begin(), distortion.end(), [](double k) { return k != 0.0; });
}

std::optional<Vec2> CameraModel::project(const Vec3& pointInCamera) const {
    const double z = pointInCamera.z();
    if (!(z > kMinDepth)) return std::nullopt;
    return normalizedToPixel(Vec2{pointInCamera.x() / z, pointInCamera.y() / z});
}

Vec2 CameraModel::distortNormalized(const Vec2& undistorted) const {
    if (!hasDistortion()) return undistorted;
    const auto [k1, k2, p1, p2, k3, k4, k5, k6] = distortion;
    const double x = undistorted.x();
    const double y = undistorted.y();
    const double r2 = x * x + y * y;
    const double radial =
        (1.0 + ((k3 * r2 + k2) * r2 + k1) * r2) / (1.0 + ((k6 * r2 + k5) * r2 + k4) * r2);
    return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
            y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

Vec2 CameraModel::undistortNormalized(const Vec2& distorted) const {
    if (!hasDistortion()) return distorted;
    const auto [k1, k2, p1, p2, k3, k4, k5, k6] = distortion;
    const double x0 = distorted.x();
    const double y0 = distorted.y();
    double x = x0;
    double y = y0;
    for (int i = 0; i < kMaxUndistortIterations; ++i) {
        const double r2 = x * x + y * y;
        const double inverseRadial =
            (1.0 + ((k6 * r2 + k5) * r2 + k4) * r2) / (1.0 + ((k3 * r2 + k2) * r2 + k1) * r2);
        // Past the fold of the radial polynomial there is no inverse; OpenCV
        // returns the input unchanged there, and so do we.
        if (!(inverseRadial > 0.0) || !std::isfinite(inverseRadial)) return distorted;
        const double deltaX = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
        const double deltaY = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
        const double nextX = (x0 - deltaX) * inverseRadial;
        const double nextY = (y0 - deltaY) * inverseRadial;
        const double change = std::max(std::abs(nextX - x), std::abs(nextY - y));
        x = nextX;
        y = nextY;
        if (change < kUndistortTolerance) break;
    }
    if (!std::isfinite(x) || !std::isfinite(y)) return distorted;
    return {x, y};
}

Vec2 CameraModel::pixelToNormalized(const Vec2& pixel) const {
    return undistortNormalized(Vec2{(pixel.x() - cx) / fx, (pixel.y() - cy) / fy});
}

Vec2 CameraModel::normalizedToPixel(const Vec2& normalized) const {
    const Vec2 d = distortNormalized(normalized);
    return {fx * d.x() + cx, fy * d.y() + cy};
}

CameraModel CameraModel::scaledTo(int newWidth, int newHeight) const {
    if (width <= 0 || height <= 0) {
        throw Error("cannot scale a camera model with image size " + std::to_string(width) + "x" +
                    std::to_string(height) + " (the calibration must give its image size)");
    }
    if (newWidth <= 0 || newHeight <= 0) {
        throw Error("cannot scale a camera model to image size " + std::to_string(newWidth) + "x" +
                    std::to_string(newHeight));
    }
    const double sx = static_cast<double>(newWidth) / width;
    const double sy = static_cast<double>(newHeight) / height;
    CameraModel scaled = *this;
    scaled.width = newWidth;
    scaled.height = newHeight;
    scaled.fx = fx * sx;
    scaled.fy = fy * sy;
    // Pixel centres sit at integer coordinates, so the image edge is at -0.5;
    // scaling about that edge (not about 0) keeps the principal point on the
    // same scene ray.
    scaled.cx = (cx + 0.5) * sx - 0.5;
    scaled.cy = (cy + 0.5) * sy - 0.5;
    return scaled;
}

}  // namespace marq
