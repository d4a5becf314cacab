#pragma once
// Private to the tracking room: the double-precision 6-DoF Gauss-Newton
// shared by the single-marker reference (square_pose.cpp) and the board
// estimator (board.cpp) — the double twin of fixed_pose.cpp's refine().

#include <span>

#include "marq/base/geometry.h"

namespace marq::track::detail {

/// Ideal pinhole intrinsics in pixels.
struct Pinhole {
    double fx = 0, fy = 0, cx = 0, cy = 0;
};

/// R with its columns made orthonormal again (Gram-Schmidt on x, then y).
Mat3 orthonormalized(const Mat3& R);

struct PointPoseLimits {
    /// A point nearer than this (in the model's unit) counts as behind the camera.
    double minDepth = 0;
    /// Iteration stops once no step component exceeds this.
    double stepTolerance = 0;
};

/// Squared pixel error of `model` under `pose` against `pixels`, or -1 when a
/// point lies nearer than limits.minDepth.
double squaredPointError(const Pinhole& k, std::span<const Vec3> model,
                         std::span<const Vec2> pixels, const Pose& pose, double minDepth);

/// Gauss-Newton on the pixel reprojection error of any number of points from
/// `pose` (updated in place): J^T J d = -J^T e on Jacobi-scaled normal
/// equations by Cholesky, steps halved up to four times until the error does
/// not grow, at most 20 iterations. Returns the squared error or -1 when the
/// start already has a point behind the camera. Allocates nothing.
double refinePointPose(const Pinhole& k, std::span<const Vec3> model, std::span<const Vec2> pixels,
                       const PointPoseLimits& limits, Pose& pose);

}  // namespace marq::track::detail
