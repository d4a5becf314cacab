// The marq pose estimator's entry point and its double-precision reference
// (the same steps as fixed_pose.cpp, in Eigen).

#include <Eigen/Dense>
#include <array>
#include <cmath>

#include "marq/track/pose.h"
#include "marq/track/undistortion_map.h"
#include "pose/fixed_pose.h"
#include "pose/point_pose.h"

namespace marq::track {
namespace {

using detail::orthonormalized;
using detail::Pinhole;

/// The marker's corners in half-edge units, marq's order.
const std::array<Vec3, 4> kCorners{Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(1, 1, 0), Vec3(-1, 1, 0)};

/// The shared Gauss-Newton over the four corners; returns the squared error or -1.
double refine(const Pinhole& k, const Quad& corners, Pose& pose) {
    return detail::refinePointPose(k, kCorners, corners, {1.0 / 1024, 1e-7}, pose);
}

bool initialPose(const Pinhole& k, const Quad& corners, Pose& pose) {
    double x[4], y[4];
    for (int i = 0; i < 4; ++i) {
        x[i] = (corners[i].x() - k.cx) / k.fx;
        y[i] = (corners[i].y() - k.cy) / k.fy;
    }
    const double sx = x[0] - x[1] + x[2] - x[3], sy = y[0] - y[1] + y[2] - y[3];
    const double dx1 = x[1] - x[2], dx2 = x[3] - x[2], dy1 = y[1] - y[2], dy2 = y[3] - y[2];
    const double w = dx1 * dy2 - dx2 * dy1;
    if (w == 0) return false;
    const double g = sx * dy2 - dx2 * sy, h = dx1 * sy - sx * dy1;
    const double a = (x[1] - x[0]) * w + g * x[1], b = (x[3] - x[0]) * w + h * x[3], c = x[0] * w;
    const double d = (y[1] - y[0]) * w + g * y[1], e = (y[3] - y[0]) * w + h * y[3], f = y[0] * w;
    Mat3 M;
    M << a, b, a + b + 2 * c, d, e, d + e + 2 * f, g, h, g + h + 2 * w;
    const double n0 = M.col(0).norm(), n1 = M.col(1).norm();
    if (n0 == 0 || n1 == 0) return false;
    const double sign = M(2, 2) < 0 ? -1 : 1;
    Mat3 R;
    R.col(0) = sign * M.col(0) / n0;
    R.col(1) = sign * M.col(1) / n1;
    pose.R = orthonormalized(R);
    pose.t = sign * M.col(2) * 2 / (n0 + n1);
    return true;
}

Pose mirroredTilt(const Pose& pose) {
    const Vec3 sight = pose.t.normalized();
    const Mat3 once = (2 * sight * sight.transpose() - Mat3::Identity()) * pose.R;
    const Vec3 normal = once.col(2);
    return {orthonormalized((2 * normal * normal.transpose() - Mat3::Identity()) * once), pose.t};
}

/// Both solutions in half-edge units; cost < 0 marks a failed one.
struct Solutions {
    Pose pose[2];
    double cost[2] = {-1, -1};
};

Solutions solveDouble(const Pinhole& k, const Quad& corners) {
    Solutions s;
    if (!initialPose(k, corners, s.pose[0])) return s;
    s.pose[1] = mirroredTilt(s.pose[0]);
    s.cost[0] = refine(k, corners, s.pose[0]);
    s.cost[1] = refine(k, corners, s.pose[1]);
    return s;
}

Solutions solveFixed(const Pinhole& k, const Quad& corners) {
    std::array<fixed::PointQ8, 4> q;
    for (int i = 0; i < 4; ++i) {
        q[i] = {static_cast<std::int32_t>(std::lround(corners[i].x() * 256)),
                static_cast<std::int32_t>(std::lround(corners[i].y() * 256))};
    }
    const fixed::IntrinsicsQ16 intrinsics{std::llround(k.fx * 65536), std::llround(k.fy * 65536),
                                          std::llround(k.cx * 65536), std::llround(k.cy * 65536)};
    const fixed::SquarePoseQ result = fixed::estimateSquarePoseQ(q, intrinsics);
    auto toPose = [](const fixed::PoseQ30& p) {
        Pose out;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j)
                out.R(i, j) = std::ldexp(static_cast<double>(p.R[i][j]), -30);
            out.t(i) = std::ldexp(static_cast<double>(p.t[i]), -30);
        }
        return out;
    };
    Solutions s;
    if (result.valid) {
        s.pose[0] = toPose(result.pose);
        s.cost[0] = 4 * std::pow(std::ldexp(static_cast<double>(result.rmsErrorQ16), -16), 2);
    }
    if (result.alternativeValid) {
        s.pose[1] = toPose(result.alternative);
        s.cost[1] =
            4 * std::pow(std::ldexp(static_cast<double>(result.alternativeRmsErrorQ16), -16), 2);
    }
    return s;
}

/// The estimator on corners already free of distortion.
PoseEstimate poseFromIdealCorners(const Quad& ideal, double markerSizeM, const CameraModel& camera,
                                  PoseArithmetic arithmetic, PoseEstimate* alternative) {
    const Pinhole k{camera.fx, camera.fy, camera.cx, camera.cy};
    const Solutions s =
        arithmetic == PoseArithmetic::FixedPoint ? solveFixed(k, ideal) : solveDouble(k, ideal);
    const double halfEdge = markerSizeM / 2;
    auto estimate = [&](int i) {
        PoseEstimate e;
        if (s.cost[i] < 0) return e;
        // Marker-frame points are in half-edge units: scale t to metres.
        e.markerToCamera = {s.pose[i].R, s.pose[i].t * halfEdge};
        e.reprojectionErrorPx = std::sqrt(s.cost[i] / 4);
        e.valid = e.markerToCamera.t.z() > 0;
        return e;
    };
    const bool secondBetter = s.cost[1] >= 0 && (s.cost[0] < 0 || s.cost[1] < s.cost[0]);
    // The fixed-point solver already returns the better one first.
    const int best = arithmetic == PoseArithmetic::Double && secondBetter ? 1 : 0;
    if (alternative != nullptr) *alternative = estimate(1 - best);
    return estimate(best);
}

}  // namespace

PoseEstimate estimateSquarePose(const Quad& corners, double markerSizeM, const CameraModel& camera,
                                PoseArithmetic arithmetic, PoseEstimate* alternative) {
    // Distortion is removed from the four corners only; the estimator then
    // works on an ideal pinhole.
    Quad ideal = corners;
    if (camera.hasDistortion()) {
        for (Vec2& c : ideal) {
            const Vec2 n = camera.pixelToNormalized(c);
            c = {camera.fx * n.x() + camera.cx, camera.fy * n.y() + camera.cy};
        }
    }
    return poseFromIdealCorners(ideal, markerSizeM, camera, arithmetic, alternative);
}

PoseEstimate estimateSquarePose(const Quad& corners, double markerSizeM, const CameraModel& camera,
                                PoseArithmetic arithmetic, const UndistortionMap& undistortion,
                                PoseEstimate* alternative) {
    Quad ideal;
    for (int i = 0; i < 4; ++i) ideal[i] = undistortion.ideal(corners[i]);
    return poseFromIdealCorners(ideal, markerSizeM, camera, arithmetic, alternative);
}

}  // namespace marq::track
