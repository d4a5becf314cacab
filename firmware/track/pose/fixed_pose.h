#pragma once
// Private to the tracking room: pose of a square marker in fixed point (no
// floating point in fixed_pose.cpp; checked with -mgeneral-regs-only).
//
// The estimator (the double reference in square_pose_reference.cpp is the
// same, step by step): homography of the four corners -> initial pose;
// Gauss-Newton on the pixel reprojection error, J^T J d = -J^T e solved by
// Cholesky on the Jacobi-scaled normal equations (thesis appendix 9.2); the
// planar ambiguity's second solution (the tilt mirrored about the line of
// sight) refined the same way; the better of the two wins.

#include <array>
#include <cstdint>

#include "marq/fixed_point.h"

namespace marq::track::fixed {

/// Pinhole intrinsics in pixels, Q16.
struct IntrinsicsQ16 {
    std::int64_t fx = 0, fy = 0, cx = 0, cy = 0;
};

/// Marker-to-camera pose: R in Q30, t in Q30 units of half the marker edge.
struct PoseQ30 {
    std::int64_t R[3][3] = {{1 << 30, 0, 0}, {0, 1 << 30, 0}, {0, 0, 1 << 30}};
    std::int64_t t[3] = {0, 0, 0};
};

struct SquarePoseQ {
    bool valid = false;
    PoseQ30 pose;
    std::int64_t rmsErrorQ16 = 0;  ///< pixels, over the four corners
    /// The other solution of the planar ambiguity, after the same refinement.
    bool alternativeValid = false;
    PoseQ30 alternative;
    std::int64_t alternativeRmsErrorQ16 = 0;
};

/// Corners (ideal, undistorted pixels) in marq's order: marker corners
/// (-1,-1) (1,-1) (1,1) (-1,1) in half-edge units, marker y up.
SquarePoseQ estimateSquarePoseQ(const std::array<PointQ8, 4>& corners, const IntrinsicsQ16& camera);

struct PointPoseQ {
    bool valid = false;
    PoseQ30 pose;
    std::int64_t rmsErrorQ16 = 0;  ///< pixels, over the points
};

/// Gauss-Newton from `initial` (the square's estimator, over any number of
/// points): `count` (>= 4) model points in Q30 of the caller's unit (keep
/// them within a few units: t is in the same unit) and their ideal pixels in
/// Q16. Used for multi-marker boards.
PointPoseQ refinePointPoseQ(const std::int64_t (*modelQ30)[3], const std::int64_t (*pixelQ16)[2],
                            int count, const IntrinsicsQ16& camera, const PoseQ30& initial);

}  // namespace marq::track::fixed
