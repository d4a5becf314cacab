// The double-precision Gauss-Newton pose refinement (point_pose.h).

#include "pose/point_pose.h"

#include <Eigen/Dense>

namespace marq::track::detail {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

}  // namespace

Mat3 orthonormalized(const Mat3& R) {
    Mat3 out;
    out.col(0) = R.col(0).normalized();
    out.col(1) = (R.col(1) - out.col(0).dot(R.col(1)) * out.col(0)).normalized();
    out.col(2) = out.col(0).cross(out.col(1));
    return out;
}

double squaredPointError(const Pinhole& k, std::span<const Vec3> model,
                         std::span<const Vec2> pixels, const Pose& pose, double minDepth) {
    double cost = 0;
    for (std::size_t i = 0; i < model.size(); ++i) {
        const Vec3 p = pose.apply(model[i]);
        if (p.z() < minDepth) return -1;
        const double u = k.fx * p.x() / p.z() + k.cx - pixels[i].x();
        const double v = k.fy * p.y() / p.z() + k.cy - pixels[i].y();
        cost += u * u + v * v;
    }
    return cost;
}

double refinePointPose(const Pinhole& k, std::span<const Vec3> model, std::span<const Vec2> pixels,
                       const PointPoseLimits& limits, Pose& pose) {
    double cost = squaredPointError(k, model, pixels, pose, limits.minDepth);
    if (cost < 0) return -1;
    for (int iteration = 0; iteration < 20; ++iteration) {
        Mat6 A = Mat6::Zero();
        Vec6 g = Vec6::Zero();
        for (std::size_t i = 0; i < model.size(); ++i) {
            const Vec3 q = pose.R * model[i];
            const Vec3 p = q + pose.t;
            Eigen::Matrix<double, 2, 3> dproj;
            dproj << k.fx / p.z(), 0, -k.fx * p.x() / (p.z() * p.z()), 0, k.fy / p.z(),
                -k.fy * p.y() / (p.z() * p.z());
            // Rotation is perturbed on the left (R' = exp(w) R): d(q)/dw = -[q]x.
            Mat3 minusSkew;
            minusSkew << 0, q.z(), -q.y(), -q.z(), 0, q.x(), q.y(), -q.x(), 0;
            Eigen::Matrix<double, 2, 6> J;
            J.leftCols<3>() = dproj * minusSkew;
            J.rightCols<3>() = dproj;
            const Eigen::Vector2d r(k.fx * p.x() / p.z() + k.cx - pixels[i].x(),
                                    k.fy * p.y() / p.z() + k.cy - pixels[i].y());
            A += J.transpose() * J;
            g += J.transpose() * r;
        }
        // Rotation and translation differ in scale by orders of magnitude;
        // Jacobi scaling keeps the Cholesky well conditioned.
        const Vec6 s = A.diagonal().cwiseSqrt();
        if ((s.array() <= 0).any()) return cost;
        Mat6 As = s.cwiseInverse().asDiagonal() * A * s.cwiseInverse().asDiagonal();
        As.diagonal().array() += 1.0 / (1 << 20);
        const Eigen::LLT<Mat6> llt(As);
        if (llt.info() != Eigen::Success) return cost;
        const Vec6 d = llt.solve(-g.cwiseQuotient(s)).cwiseQuotient(s);
        bool improved = false;
        for (int halvings = 0; halvings < 5 && !improved; ++halvings) {
            const Vec6 step = d / (1 << halvings);
            Mat3 W;
            W << 0, -step(2), step(1), step(2), 0, -step(0), -step(1), step(0), 0;
            const Pose candidate{orthonormalized((Mat3::Identity() + W + W * W / 2) * pose.R),
                                 pose.t + step.tail<3>()};
            const double c = squaredPointError(k, model, pixels, candidate, limits.minDepth);
            if (c >= 0 && c <= cost) {
                pose = candidate;
                cost = c;
                improved = true;
            }
        }
        if (!improved || d.cwiseAbs().maxCoeff() < limits.stepTolerance) break;
    }
    return cost;
}

}  // namespace marq::track::detail
