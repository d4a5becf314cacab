// Marker pose from corners: exact on synthetic projections, with and without
// lens distortion, and with noisy corners.

#include <gtest/gtest.h>

#include <random>

#include "marq/track/pose.h"

namespace {

marq::CameraModel camera(bool distorted) {
    marq::CameraModel c;
    c.width = 640;
    c.height = 480;
    c.fx = 600;
    c.fy = 605;
    c.cx = 321.5;
    c.cy = 238.0;
    if (distorted) c.distortion = {-0.28, 0.07, 1e-3, -5e-4, 0, 0, 0, 0};
    return c;
}

marq::Pose tiltedPose() {
    marq::Pose pose;
    pose.R = (Eigen::AngleAxisd(2.7, marq::Vec3(0.2, 1.0, 0.1).normalized())).toRotationMatrix();
    // Face the camera: the marker's +z must point back towards the origin.
    if (pose.R.col(2).z() > 0) pose.R = Eigen::AngleAxisd(M_PI, marq::Vec3::UnitX()) * pose.R;
    pose.t = {0.05, -0.03, 0.45};
    return pose;
}

marq::Quad project(const marq::Pose& pose, const marq::CameraModel& cam, double size) {
    marq::Quad q;
    const auto object = marq::markerCornersInMarkerFrame(size);
    for (int i = 0; i < 4; ++i) q[i] = *cam.project(pose.apply(object[i]));
    return q;
}

TEST(MarkerPose, RecoversTheExactPose) {
    for (bool distorted : {false, true}) {
        const auto cam = camera(distorted);
        const marq::Pose truth = tiltedPose();
        const auto estimate = marq::track::estimateMarkerPose(project(truth, cam, 0.08), 0.08, cam);
        ASSERT_TRUE(estimate.valid);
        EXPECT_LT((estimate.markerToCamera.t - truth.t).norm(), 1e-7) << "distorted " << distorted;
        EXPECT_LT((estimate.markerToCamera.R - truth.R).norm(), 1e-6);
        EXPECT_LT(estimate.reprojectionErrorPx, 1e-6);
        EXPECT_NEAR(estimate.markerToCamera.R.determinant(), 1.0, 1e-9);
    }
}

TEST(MarkerPose, DegradesGracefullyWithNoisyCorners) {
    const auto cam = camera(true);
    const marq::Pose truth = tiltedPose();
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 0.3);
    for (int trial = 0; trial < 20; ++trial) {
        auto corners = project(truth, cam, 0.08);
        for (auto& c : corners) c += marq::Vec2(noise(rng), noise(rng));
        const auto estimate = marq::track::estimateMarkerPose(corners, 0.08, cam);
        ASSERT_TRUE(estimate.valid);
        EXPECT_LT((estimate.markerToCamera.t - truth.t).norm(), 0.01);
        EXPECT_LT(estimate.reprojectionErrorPx, 1.0);
        EXPECT_GT(estimate.reprojectionErrorPx, 0.0);
    }
}

}  // namespace
