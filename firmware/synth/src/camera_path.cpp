#include "marq/synth/camera_path.h"

#include <cmath>
#include <numbers>

namespace marq::synth {

Pose lookAt(const Vec3& position, const Vec3& target, double rollRad) {
    const Vec3 forward = (target - position).normalized();
    Vec3 right = forward.cross(Vec3::UnitY());
    if (right.norm() < 1e-9) right = Vec3::UnitX();  // looking straight along the board's y
    right.normalize();
    const Vec3 down = forward.cross(right);
    const Eigen::AngleAxisd roll(rollRad, forward);
    Mat3 cameraToBoard;
    cameraToBoard.col(0) = roll * right;
    cameraToBoard.col(1) = roll * down;
    cameraToBoard.col(2) = forward;
    Pose boardToCamera;
    boardToCamera.R = cameraToBoard.transpose();
    boardToCamera.t = -(boardToCamera.R * position);
    return boardToCamera;
}

Pose orbitPose(double phase) {
    constexpr double kTau = 2.0 * std::numbers::pi;
    const double a = kTau * phase;
    const double distance = 0.50 + 0.12 * std::sin(a);
    const double azimuth = 0.60 * std::sin(a);                  // around the board normal
    const double tilt = 0.35 + 0.25 * std::sin(2.0 * a + 1.0);  // away from the normal
    const double roll = 0.30 * std::sin(1.5 * a);
    const Vec3 target{0.16 * std::sin(a + 0.7), 0.10 * std::cos(2.0 * a), 0.0};
    const Vec3 direction{std::sin(tilt) * std::sin(azimuth), -std::sin(tilt) * std::cos(azimuth),
                         std::cos(tilt)};
    return lookAt(target + distance * direction, target, roll);
}

}  // namespace marq::synth
