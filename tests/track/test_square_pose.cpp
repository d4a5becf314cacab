// The marq pose estimator: fixed point against its double reference and
// both against the ground truth of `marq synth` recordings.

#include <gtest/gtest.h>

#include <cmath>

#include "marq/base/calibration.h"
#include "marq/capture/y4m_source.h"
#include "marq/track/pose.h"
#include "marq/track/tracker.h"
#include "support/ground_truth.h"

namespace {

using marq::testing::generated;
using marq::track::PoseArithmetic;

double angleBetweenDeg(const marq::Mat3& a, const marq::Mat3& b) {
    const double c = std::clamp(((a.transpose() * b).trace() - 1) / 2, -1.0, 1.0);
    return std::acos(c) * 180.0 / M_PI;
}

marq::Pose truthPose(const marq::testing::TruthMarker& m) {
    marq::Pose p;
    p.R << m.R[0], m.R[1], m.R[2], m.R[3], m.R[4], m.R[5], m.R[6], m.R[7], m.R[8];
    p.t = {m.t[0], m.t[1], m.t[2]};
    return p;
}

struct Agreement {
    int poses = 0;
    double worstRelativeT = 0, worstAngleDeg = 0;
    void add(const marq::Pose& a, const marq::Pose& b) {
        ++poses;
        worstRelativeT = std::max(worstRelativeT, (a.t - b.t).norm() / b.t.norm());
        worstAngleDeg = std::max(worstAngleDeg, angleBetweenDeg(a.R, b.R));
    }
};

TEST(SquarePose, FixedPointAndReferenceRecoverTheTruthFromExactCorners) {
    const auto truth = marq::testing::loadGroundTruth(generated("small.json"));
    const marq::CameraModel camera = marq::loadCalibration(generated("small.calib.yaml"));
    Agreement fixedVsTruth, doubleVsTruth, fixedVsDouble;
    for (const auto& frame : truth.frames) {
        for (const auto& m : frame.markers) {
            if (!m.fullyVisible) continue;
            marq::Quad corners;
            for (int c = 0; c < 4; ++c) corners[c] = {m.corners[c][0], m.corners[c][1]};
            const auto q = marq::track::estimateSquarePose(corners, truth.markerSize, camera,
                                                           PoseArithmetic::FixedPoint);
            const auto d = marq::track::estimateSquarePose(corners, truth.markerSize, camera,
                                                           PoseArithmetic::Double);
            ASSERT_TRUE(q.valid);
            ASSERT_TRUE(d.valid);
            EXPECT_LT(q.reprojectionErrorPx, 0.01);
            fixedVsTruth.add(q.markerToCamera, truthPose(m));
            doubleVsTruth.add(d.markerToCamera, truthPose(m));
            fixedVsDouble.add(q.markerToCamera, d.markerToCamera);
        }
    }
    ASSERT_GT(fixedVsTruth.poses, 40);
    EXPECT_LT(fixedVsDouble.worstRelativeT, 0.005);
    EXPECT_LT(fixedVsDouble.worstAngleDeg, 0.2);
    EXPECT_LT(fixedVsTruth.worstRelativeT, 0.005);
    EXPECT_LT(fixedVsTruth.worstAngleDeg, 0.2);
    EXPECT_LT(doubleVsTruth.worstRelativeT, 0.005);
    EXPECT_LT(doubleVsTruth.worstAngleDeg, 0.2);
    RecordProperty("fixed_vs_double_deg", std::to_string(fixedVsDouble.worstAngleDeg));
}

TEST(SquarePose, FixedPointAgreesWithTheReferenceOnDetectedCorners) {
    const auto truth = marq::testing::loadGroundTruth(generated("small.json"));
    marq::track::TrackerConfig config;
    config.backend = "marq";
    config.camera = marq::loadCalibration(generated("small.calib.yaml"));
    auto tracker = marq::track::createTracker(config);
    marq::capture::Y4mSource source(generated("small.y4m"));
    marq::capture::FrameRef frame;
    Agreement fixedVsDouble, fixedVsTruth, doubleVsTruth;
    std::size_t index = 0;
    while (nextFrame(source, frame)) {
        const auto found = tracker->detect(
            {frame->luma().data, frame->width, frame->height, frame->luma().stride, 1});
        for (const auto& d : found) {
            for (const auto& m : truth.frames.at(index).markers) {
                if (m.id != d.id || !m.fullyVisible) continue;
                const auto q = marq::track::estimateSquarePose(
                    d.corners, truth.markerSize, *config.camera, PoseArithmetic::FixedPoint);
                const auto r = marq::track::estimateSquarePose(
                    d.corners, truth.markerSize, *config.camera, PoseArithmetic::Double);
                ASSERT_TRUE(q.valid && r.valid);
                fixedVsDouble.add(q.markerToCamera, r.markerToCamera);
                fixedVsTruth.add(q.markerToCamera, truthPose(m));
                doubleVsTruth.add(r.markerToCamera, truthPose(m));
            }
        }
        ++index;
    }
    ASSERT_GT(fixedVsDouble.poses, 40);
    EXPECT_LT(fixedVsDouble.worstRelativeT, 0.005);
    EXPECT_LT(fixedVsDouble.worstAngleDeg, 0.2);
    // Against the truth the corners' own error dominates (a few 1/100 px).
    EXPECT_LT(fixedVsTruth.worstRelativeT, 0.005);
    EXPECT_LT(doubleVsTruth.worstRelativeT, 0.005);
    EXPECT_LT(fixedVsTruth.worstAngleDeg, 2.0);
    std::printf(
        "detected corners: fixed-double %.5f %% %.4f deg; fixed-truth %.4f %% %.3f deg; "
        "double-truth %.4f %% %.3f deg\n",
        100 * fixedVsDouble.worstRelativeT, fixedVsDouble.worstAngleDeg,
        100 * fixedVsTruth.worstRelativeT, fixedVsTruth.worstAngleDeg,
        100 * doubleVsTruth.worstRelativeT, doubleVsTruth.worstAngleDeg);
}

TEST(SquarePose, KeepsTheTrueSolutionOfTheAmbiguityAndReportsTheOther) {
    // A nearly frontal marker, where the two solutions are closest.
    marq::CameraModel camera;
    camera.width = 640;
    camera.height = 480;
    camera.fx = camera.fy = 600;
    camera.cx = 319.5;
    camera.cy = 239.5;
    for (double tiltDeg : {3.0, 10.0, 25.0, 50.0}) {
        marq::Pose truth;
        truth.R = Eigen::AngleAxisd(M_PI, marq::Vec3::UnitX()).toRotationMatrix() *
                  Eigen::AngleAxisd(tiltDeg * M_PI / 180, marq::Vec3(1, 1, 0).normalized())
                      .toRotationMatrix();
        truth.t = {0.04, -0.02, 0.6};
        marq::Quad corners;
        const auto object = marq::markerCornersInMarkerFrame(0.1);
        for (int i = 0; i < 4; ++i) corners[i] = *camera.project(truth.apply(object[i]));
        for (auto arithmetic : {PoseArithmetic::FixedPoint, PoseArithmetic::Double}) {
            marq::track::PoseEstimate other;
            const auto best =
                marq::track::estimateSquarePose(corners, 0.1, camera, arithmetic, &other);
            ASSERT_TRUE(best.valid);
            EXPECT_LT(angleBetweenDeg(best.markerToCamera.R, truth.R), 0.05) << tiltDeg;
            EXPECT_LT((best.markerToCamera.t - truth.t).norm(), 1e-4);
            if (other.valid) {
                EXPECT_GE(other.reprojectionErrorPx, best.reprojectionErrorPx);
            }
        }
    }
}

}  // namespace
