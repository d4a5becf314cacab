#pragma once
/// \file
/// Pose of a square marker from its four image corners.

#include "marq/base/camera_model.h"
#include "marq/base/geometry.h"

namespace marq::track {

struct PoseEstimate {
    Pose markerToCamera;
    double reprojectionErrorPx = 0;  ///< RMS over the corners
    bool valid = false;
};

/// Initial pose from the homography of the undistorted corners, refined by
/// Gauss-Newton on the reprojection error (distortion included).
PoseEstimate estimateMarkerPose(const Quad& corners, double markerSizeM, const CameraModel& camera);

/// How the marq estimator computes: fixed point (the default on the device)
/// or double precision (its reference, for tests).
enum class PoseArithmetic { FixedPoint, Double };

/// The marq estimator: lens distortion removed from the corners, initial pose
/// from the homography, Gauss-Newton on the pixel error (J^T J d = -J^T e by
/// Cholesky), and the planar ambiguity resolved by refining both solutions
/// and keeping the one with the smaller error. `alternative`, when given,
/// receives the other solution (invalid if it failed).
PoseEstimate estimateSquarePose(const Quad& corners, double markerSizeM, const CameraModel& camera,
                                PoseArithmetic arithmetic, PoseEstimate* alternative = nullptr);

}  // namespace marq::track
