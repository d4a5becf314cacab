#pragma once
/// \file
/// Geometry vocabulary shared by tracking, compositing and synthesis.
///
/// Conventions used throughout marq:
/// - Image coordinates are pixels with the centre of pixel (0,0) at (0,0)
///   (OpenCV's convention), x to the right, y down.
/// - The camera frame is x right, y down, z forward (OpenCV pinhole).
/// - A marker frame has its origin at the marker centre, x to the marker's
///   right, y to the marker's top, z out of the printed face (towards a camera
///   that sees it). Corners are listed bottom-left, bottom-right, top-right,
///   top-left — the order of libapriltag's apriltag_detection_t::p.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace marq {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// A rigid transform x_to = R * x_from + t (metres).
struct Pose {
    Mat3 R = Mat3::Identity();
    Vec3 t = Vec3::Zero();

    Vec3 apply(const Vec3& x) const { return R * x + t; }
    Pose inverse() const { return {R.transpose(), -(R.transpose() * t)}; }
    Pose operator*(const Pose& other) const { return {R * other.R, R * other.t + t}; }
};

using Quad = std::array<Vec2, 4>;

/// Corner positions of a square marker of edge length `size` (metres) in its
/// own frame, in marq's corner order.
inline std::array<Vec3, 4> markerCornersInMarkerFrame(double size) {
    const double h = size / 2.0;
    return {Vec3{-h, -h, 0.0}, Vec3{h, -h, 0.0}, Vec3{h, h, 0.0}, Vec3{-h, h, 0.0}};
}

}  // namespace marq
