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

}  // namespace marq::track
