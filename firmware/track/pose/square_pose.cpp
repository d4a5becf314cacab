// The marq pose estimator's entry point and its double-precision reference
// (the same steps as fixed_pose.cpp, in Eigen).

#include <Eigen/Dense>
#include <cmath>

#include "marq/track/pose.h"
#include "marq/track/undistortion_map.h"
#include "pose/fixed_pose.h"

namespace marq::track {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;

constexpr int kCornerX[4] = {-1, 1, 1, -1};
constexpr int kCornerY[4] = {-1, -1, 1, 1};

struct Pinhole {
    double fx, fy, cx, cy;
};

bool residuals(const Pinhole& k, const Quad& corners, const Pose& pose,
               Eigen::Matrix<double, 8, 1>& r) {
    for (int i = 0; i < 4; ++i) {
        const Vec3 p = pose.R * Vec3(kCornerX[i], kCornerY[i], 0) + pose.t;
        if (p.z() < 1.0 / 1024) return false;
        r(2 * i) = k.fx * p.x() / p.z() + k.cx - corners[i].x();
        r(2 * i + 1) = k.fy * p.y() / p.z() + k.cy - corners[i].y();
    }
    return true;
}

Mat3 orthonormalized(const Mat3& R) {
    Mat3 out;
    out.col(0) = R.col(0).normalized();
    out.col(1) = (R.col(1) - out.col(0).dot(R.col(1)) * out.col(0)).normalized();
    out.col(2) = out.col(0).cross(out.col(1));
    return out;
}

/// Gauss-Newton, Jacobi-scaled normal equations solved by Cholesky; returns
/// the squared error or -1.
double refine(const Pinhole& k, const Quad& corners, Pose& pose) {
    Eigen::Matrix<double, 8, 1> r;
    if (!residuals(k, corners, pose, r)) return -1;
    double cost = r.squaredNorm();
    for (int iteration = 0; iteration < 20; ++iteration) {
        Eigen::Matrix<double, 8, 6> J;
        for (int i = 0; i < 4; ++i) {
            const Vec3 q = pose.R * Vec3(kCornerX[i], kCornerY[i], 0);
            const Vec3 p = q + pose.t;
            Eigen::Matrix<double, 2, 3> dproj;
            dproj << k.fx / p.z(), 0, -k.fx * p.x() / (p.z() * p.z()), 0, k.fy / p.z(),
                -k.fy * p.y() / (p.z() * p.z());
            Mat3 minusSkew;
            minusSkew << 0, q.z(), -q.y(), -q.z(), 0, q.x(), q.y(), -q.x(), 0;
            J.block<2, 3>(2 * i, 0) = dproj * minusSkew;
            J.block<2, 3>(2 * i, 3) = dproj;
        }
        const Eigen::Matrix<double, 6, 6> A = J.transpose() * J;
        const Vec6 g = J.transpose() * r;
        const Vec6 s = A.diagonal().cwiseSqrt();
        if ((s.array() <= 0).any()) return cost;
        Eigen::Matrix<double, 6, 6> As =
            s.cwiseInverse().asDiagonal() * A * s.cwiseInverse().asDiagonal();
        As.diagonal().array() += 1.0 / (1 << 20);
        const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(As);
        if (llt.info() != Eigen::Success) return cost;
        const Vec6 d = llt.solve(-g.cwiseQuotient(s)).cwiseQuotient(s);
        bool improved = false;
        for (int halvings = 0; halvings < 5 && !improved; ++halvings) {
            const Vec6 step = d / (1 << halvings);
            Mat3 W;
            W << 0, -step(2), step(1), step(2), 0, -step(0), -step(1), step(0), 0;
            Pose candidate{orthonormalized((Mat3::Identity() + W + W * W / 2) * pose.R),
                           pose.t + step.tail<3>()};
            Eigen::Matrix<double, 8, 1> rc;
            if (residuals(k, corners, candidate, rc) && rc.squaredNorm() <= cost) {
                pose = candidate;
                r = rc;
                cost = rc.squaredNorm();
                improved = true;
            }
        }
        if (!improved || d.cwiseAbs().maxCoeff() < 1e-7) break;
    }
    return cost;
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
