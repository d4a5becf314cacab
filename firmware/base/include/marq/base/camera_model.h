#pragma once
/// \file
/// Pinhole camera with OpenCV's lens distortion models (plumb_bob: k1 k2 p1 p2
/// [k3]; rational_polynomial: k1 k2 p1 p2 k3 k4 k5 k6).

#include <array>
#include <optional>

#include "marq/base/geometry.h"

namespace marq {

struct CameraModel {
    int width = 0;  ///< image size the calibration was made for, pixels
    int height = 0;
    double fx = 0, fy = 0, cx = 0, cy = 0;  ///< intrinsics, pixels
    /// k1 k2 p1 p2 k3 k4 k5 k6; unused terms are zero.
    std::array<double, 8> distortion{};

    bool hasDistortion() const;

    /// Projects a point in the camera frame to pixels, distortion applied.
    /// Returns nullopt for points at or behind the camera plane (z <= 1e-9).
    std::optional<Vec2> project(const Vec3& pointInCamera) const;

    /// Applies the distortion model to normalized coordinates (x/z, y/z).
    Vec2 distortNormalized(const Vec2& undistorted) const;
    /// Inverse of distortNormalized, by fixed-point iteration (as OpenCV's
    /// undistortPoints); converges for the distortions real lenses have.
    Vec2 undistortNormalized(const Vec2& distorted) const;

    /// Pixel -> undistorted normalized image coordinates.
    Vec2 pixelToNormalized(const Vec2& pixel) const;
    /// Undistorted normalized coordinates -> pixel (distortion applied).
    Vec2 normalizedToPixel(const Vec2& normalized) const;

    /// The same camera for an image scaled to width x height (intrinsics scale,
    /// distortion is unchanged). Used when the video differs from the calibration.
    CameraModel scaledTo(int newWidth, int newHeight) const;
};

}  // namespace marq
