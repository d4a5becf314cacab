#include <Eigen/Dense>
#include <cmath>

#include "marq/track/pose.h"

namespace marq::track {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Residuals = Eigen::Matrix<double, 8, 1>;

/// Homography mapping marker-plane points (X, Y) to normalized image points,
/// from four correspondences by the direct linear transform.
Mat3 homographyFromCorners(const std::array<Vec3, 4>& object, const std::array<Vec2, 4>& image) {
    Eigen::Matrix<double, 8, 9> A;
    for (int i = 0; i < 4; ++i) {
        const double X = object[i].x(), Y = object[i].y();
        const double u = image[i].x(), v = image[i].y();
        A.row(2 * i) << X, Y, 1, 0, 0, 0, -u * X, -u * Y, -u;
        A.row(2 * i + 1) << 0, 0, 0, X, Y, 1, -v * X, -v * Y, -v;
    }
    Eigen::JacobiSVD<Eigen::Matrix<double, 8, 9>> svd(A, Eigen::ComputeFullV);
    const Eigen::Matrix<double, 9, 1> h = svd.matrixV().col(8);
    Mat3 H;
    H << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
    return H;
}

Mat3 nearestRotation(const Mat3& M) {
    Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Mat3 R = svd.matrixU() * svd.matrixV().transpose();
    if (R.determinant() < 0) {
        Mat3 U = svd.matrixU();
        U.col(2) *= -1;
        R = U * svd.matrixV().transpose();
    }
    return R;
}

Pose poseFromHomography(const Mat3& H) {
    double scale = 2.0 / (H.col(0).norm() + H.col(1).norm());
    // The marker is in front of the camera: positive depth.
    if (H(2, 2) * scale < 0) scale = -scale;
    Mat3 M;
    M.col(0) = scale * H.col(0);
    M.col(1) = scale * H.col(1);
    M.col(2) = M.col(0).cross(M.col(1));
    return {nearestRotation(M), scale * H.col(2)};
}

bool residuals(const Pose& pose, const std::array<Vec3, 4>& object, const Quad& corners,
               const CameraModel& camera, Residuals& out) {
    for (int i = 0; i < 4; ++i) {
        const auto p = camera.project(pose.apply(object[i]));
        if (!p) return false;
        out.segment<2>(2 * i) = *p - corners[i];
    }
    return true;
}

Pose perturbed(const Pose& pose, const Vec6& delta) {
    const Vec3 w = delta.head<3>();
    const double angle = w.norm();
    const Mat3 dR =
        angle < 1e-15 ? Mat3::Identity() : Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
    return {dR * pose.R, pose.t + delta.tail<3>()};
}

}  // namespace

PoseEstimate estimateMarkerPose(const Quad& corners, double markerSizeM,
                                const CameraModel& camera) {
    const std::array<Vec3, 4> object = markerCornersInMarkerFrame(markerSizeM);
    std::array<Vec2, 4> normalized;
    for (int i = 0; i < 4; ++i) normalized[i] = camera.pixelToNormalized(corners[i]);

    PoseEstimate estimate;
    Pose pose = poseFromHomography(homographyFromCorners(object, normalized));
    Residuals r;
    if (!residuals(pose, object, corners, camera, r)) return estimate;

    // Levenberg-Marquardt on the pixel reprojection error (distortion
    // included), with a left-multiplied rotation increment.
    double lambda = 1e-3;
    double cost = r.squaredNorm();
    for (int iteration = 0; iteration < 30 && cost > 1e-20; ++iteration) {
        Eigen::Matrix<double, 8, 6> J;
        for (int k = 0; k < 6; ++k) {
            const double h = k < 3 ? 1e-7 : 1e-7 * std::max(1.0, pose.t.norm());
            Vec6 step = Vec6::Zero();
            step(k) = h;
            Residuals plus, minus;
            if (!residuals(perturbed(pose, step), object, corners, camera, plus) ||
                !residuals(perturbed(pose, -step), object, corners, camera, minus)) {
                return estimate;
            }
            J.col(k) = (plus - minus) / (2 * h);
        }
        const Eigen::Matrix<double, 6, 6> JtJ = J.transpose() * J;
        const Vec6 Jtr = J.transpose() * r;
        bool improved = false;
        for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
            Eigen::Matrix<double, 6, 6> A = JtJ;
            A.diagonal() *= (1.0 + lambda);
            const Vec6 delta = A.ldlt().solve(-Jtr);
            const Pose candidate = perturbed(pose, delta);
            Residuals rc;
            if (residuals(candidate, object, corners, camera, rc) && rc.squaredNorm() < cost) {
                pose = candidate;
                r = rc;
                const double previous = cost;
                cost = rc.squaredNorm();
                lambda = std::max(lambda * 0.3, 1e-9);
                improved = true;
                if (previous - cost < 1e-14 * previous) iteration = 1000;
            } else {
                lambda *= 10;
            }
        }
        if (!improved) break;
    }
    estimate.markerToCamera = pose;
    estimate.reprojectionErrorPx = std::sqrt(cost / 4.0);
    estimate.valid = pose.t.z() > 0;
    return estimate;
}

}  // namespace marq::track
