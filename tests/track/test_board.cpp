// Multi-marker boards: ARToolKit's file format, the board pose on
// ARToolKitPlus's markerboard sample, against ground truth on rendered
// views (better than any single marker), and under occlusion.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <vector>

#include "artk_samples.h"
#include "marq/base/error.h"
#include "marq/synth/board.h"
#include "marq/synth/camera_path.h"
#include "marq/track/board.h"
#include "marq/track/tracker.h"
#include "support/alloc_counter.h"

namespace {

using marq::Pose;
using marq::Vec3;
using marq::track::Board;
using marq::track::BoardEstimator;
using marq::track::PoseArithmetic;

using marq::test::artkCamera;
using marq::test::artkLuma;
using marq::test::artkSample;

double angleDeg(const marq::Mat3& a, const marq::Mat3& b) {
    return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / std::numbers::pi;
}

std::filesystem::path writeTemp(const std::string& name, const std::string& text) {
    const auto path = std::filesystem::temp_directory_path() / ("marq_test_board_" + name);
    std::ofstream(path) << text;
    return path;
}

TEST(BoardFile, ReadsARToolKitPlusMarkerboard) {
    const auto file = artkSample("markerboard_480-499.cfg");
    if (!std::filesystem::exists(file)) GTEST_SKIP() << "ARToolKitPlus samples not present";
    const Board board = marq::track::loadArtkMultiMarkerConfig(file, 0.001);
    ASSERT_EQ(board.markers.size(), 20u);
    // 4 rows x 5 columns, 40 mm markers, 50 mm pitch; 480 at (-100, 75) mm.
    EXPECT_EQ(board.markers[0].id, 480);
    EXPECT_EQ(board.markers[19].id, 499);
    const auto& c = board.markers[0].corners;  // bottom-left, bottom-right, top-right, top-left
    EXPECT_NEAR(c[0].x(), -0.120, 1e-12);
    EXPECT_NEAR(c[0].y(), 0.055, 1e-12);
    EXPECT_NEAR(c[2].x(), -0.080, 1e-12);
    EXPECT_NEAR(c[2].y(), 0.095, 1e-12);
    EXPECT_NEAR(board.markers[19].corners[2].x(), 0.120, 1e-12);
    EXPECT_NEAR(board.markers[19].corners[2].y(), -0.055, 1e-12);
}

TEST(BoardFile, RejectsBadFilesWithFileAndLine) {
    auto expectError = [](const std::string& text, const std::string& expected) {
        const auto path = writeTemp("bad.cfg", text);
        try {
            marq::track::loadArtkMultiMarkerConfig(path, 0.001);
            ADD_FAILURE() << "accepted: " << text;
        } catch (const marq::Error& e) {
            EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
        }
    };
    expectError("# count\n1\n7\n40\n0 0\n1 0 0 0\n0 1 0 0\n0 0 1\n", ":8: unexpected end of file");
    expectError("1\npatt.hiro\n40\n0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n", ":2: expected a marker id");
    expectError("1\n7\n40\n0 zero\n1 0 0 0\n0 1 0 0\n0 0 1 0\n", ":4: expected the centre y");
    expectError("2\n7\n40\n0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n7\n40\n0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n",
                ":8: marker id 7 appears twice");
    expectError("1\n7\n40\n0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n9\n", ":8: unexpected '9'");
}

TEST(BoardPose, AgreesWithARToolKitPlusOnItsMarkerboard) {
    const auto sample = artkLuma("markerboard_480-499.raw");
    if (!sample) GTEST_SKIP() << "ARToolKitPlus samples not present";
    const std::vector<std::uint8_t>& luma = *sample;
    ASSERT_EQ(luma.size(), 320U * 240U);

    marq::track::TrackerConfig config;
    config.families = {marq::track::MarkerFamily::ArtkSimpleThin};
    config.camera = artkCamera();
    config.boards = {
        marq::track::loadArtkMultiMarkerConfig(artkSample("markerboard_480-499.cfg"), 0.001)};
    for (PoseArithmetic arithmetic : {PoseArithmetic::FixedPoint, PoseArithmetic::Double}) {
        config.poseArithmetic = arithmetic;
        auto tracker = marq::track::createTracker(config);
        const auto found = tracker->detect({luma.data(), 320, 240, 320, 1});
        std::set<int> ids;
        for (const auto& d : found) ids.insert(d.id);
        // ARToolKitPlus (threshold 150, 32 candidates) reads these ten; the
        // other ten are cut by the image border or too foreshortened.
        for (int id : {487, 488, 489, 491, 492, 493, 494, 496, 497, 498})
            EXPECT_TRUE(ids.count(id)) << id;
        for (int id : ids) EXPECT_TRUE(id >= 480 && id <= 499) << "wrong id " << id;
        ASSERT_EQ(tracker->boardPoses().size(), 1u);
        const auto& pose = tracker->boardPoses()[0];
        ASSERT_TRUE(pose.valid);
        EXPECT_GE(pose.markersUsed, 10);
        // ARToolKitPlus's RPP board pose from the same ten markers (notes
        // 3.4), millimetres. Its camera file (the PGR lens, which the notes
        // used for every sample) does not fit this photo: the board's corners
        // reproject 13 px RMS off under it (0.9 px under the Logitech
        // calibration, see below), so estimators that weigh errors
        // differently disagree. ARToolKitPlus's own five poses of this view
        // (RPP, ORIGINAL, HULL_FOUR, 4 or 10 markers, two thresholds) spread
        // by up to 6.8 degrees and 158..181 mm in depth: agreement within 7
        // degrees and 5 % of the distance is what the reference defines.
        marq::Mat3 artkR;
        artkR << 0.993807, 0.017170, -0.109782, -0.071823, -0.654589, -0.752566, -0.084784,
            0.755790, -0.649302;
        const Vec3 artkT(0.006338137, -0.013820282, 0.181413452);
        EXPECT_LT((pose.boardToCamera.t - artkT).norm(), 0.05 * artkT.norm())
            << pose.boardToCamera.t.transpose();
        EXPECT_LT(angleDeg(pose.boardToCamera.R, artkR), 7.0);
        std::printf(
            "markerboard (%s): %d markers, t = (%.2f, %.2f, %.2f) mm, %.2f deg from "
            "ARToolKitPlus, rms %.3f px\n",
            arithmetic == PoseArithmetic::FixedPoint ? "fixed" : "double", pose.markersUsed,
            pose.boardToCamera.t.x() * 1000, pose.boardToCamera.t.y() * 1000,
            pose.boardToCamera.t.z() * 1000, angleDeg(pose.boardToCamera.R, artkR),
            pose.reprojectionErrorPx);
    }
    // Under the Logitech Notebook Pro calibration shipped beside it, the
    // board's 60 corners fit within a pixel: the board file, the corner
    // order and the estimator agree with the photo.
    marq::CameraModel logitech;
    logitech.width = 320;
    logitech.height = 240;
    logitech.cx = 330.27758683 / 2;
    logitech.cy = 228.10613101 / 2;
    logitech.fx = 891.32055276 / 2;
    logitech.fy = 888.49662308 / 2;
    logitech.distortion = {-0.049480034, 0.215863228, -0.001997734, -0.003151873, 0, 0, 0, 0};
    config.camera = logitech;
    config.poseArithmetic = PoseArithmetic::FixedPoint;
    auto tracker = marq::track::createTracker(config);
    tracker->detect({luma.data(), 320, 240, 320, 1});
    const auto& pose = tracker->boardPoses()[0];
    ASSERT_TRUE(pose.valid);
    EXPECT_GE(pose.markersUsed, 15);
    EXPECT_LT(pose.reprojectionErrorPx, 1.2);
    std::printf("markerboard (Logitech calibration): %d markers, rms %.3f px\n", pose.markersUsed,
                pose.reprojectionErrorPx);
}

/// A 4 x 3 board of 4 cm tag36h11 markers rendered with sensor noise.
struct RenderedBoard {
    marq::synth::BoardLayout layout;
    Board board;
    marq::CameraModel camera{640, 480, 600, 600, 319.5, 239.5, {}};

    RenderedBoard() {
        std::vector<int> ids;
        for (int i = 0; i < 12; ++i) ids.push_back(3 * i + 1);
        layout = marq::synth::gridBoardLayout(0.04, ids, 4);
        layout.paperWidthM = 0.36;
        layout.paperHeightM = 0.28;
        board.name = "grid";
        board.family = marq::track::MarkerFamily::Tag36h11;
        for (const auto& m : layout.markers) {
            marq::track::BoardMarker marker{m.id, {}};
            const auto corners = marq::markerCornersInMarkerFrame(layout.markerSizeM);
            for (int c = 0; c < 4; ++c) marker.corners[c] = m.centre + corners[c];
            board.markers.push_back(marker);
        }
    }
};

/// Views from a half circle around the board, 35..55 cm away.
Pose viewOf(int i, int count) {
    const double a = -0.6 + 1.2 * i / (count - 1);
    const Vec3 position(0.35 * std::sin(a), -0.15 + 0.1 * std::cos(3 * a),
                        0.35 + 0.1 * std::cos(a));
    return marq::synth::lookAt(position, Vec3(0.01, -0.01, 0), 0.2 * a);
}

TEST(BoardPose, BeatsSingleMarkerPosesAgainstGroundTruth) {
    RenderedBoard scene;
    const marq::synth::BoardTexture texture(scene.layout);
    marq::synth::Effects effects;
    effects.noiseSigma = 4;
    effects.blurSigma = 0.6;
    std::vector<float> scratch;
    std::vector<std::uint8_t> luma;

    marq::track::TrackerConfig config;
    config.camera = scene.camera;
    config.markerSizeM = scene.layout.markerSizeM;
    config.boards = {scene.board};
    auto tracker = marq::track::createTracker(config);
    config.poseArithmetic = PoseArithmetic::Double;
    auto reference = marq::track::createTracker(config);

    const int views = 12;
    double boardT = 0, boardR = 0, singleT = 0, singleR = 0, fixedVsDouble = 0;
    int singles = 0;
    for (int i = 0; i < views; ++i) {
        const Pose truth = viewOf(i, views);
        marq::synth::renderBoardView(texture, scene.camera, truth, 2, effects, 100 + i, scratch,
                                     luma);
        const marq::track::LumaView view{luma.data(), 640, 480, 640, 1};
        const auto found = tracker->detect(view);
        ASSERT_GE(found.size(), 8u) << "view " << i;
        const auto& board = tracker->boardPoses()[0];
        ASSERT_TRUE(board.valid) << "view " << i;
        EXPECT_EQ(board.markersUsed, static_cast<int>(found.size()));
        boardT += (board.boardToCamera.t - truth.t).squaredNorm();
        boardR += std::pow(angleDeg(board.boardToCamera.R, truth.R), 2);
        for (const auto& d : found) {
            ASSERT_TRUE(d.hasPose);
            // The marker's pose says where the board is: board = marker - centre.
            Vec3 centre = Vec3::Zero();
            for (const auto& m : scene.layout.markers)
                if (m.id == d.id) centre = m.centre;
            const Pose boardFromMarker{d.markerToCamera.R,
                                       d.markerToCamera.t - d.markerToCamera.R * centre};
            singleT += (boardFromMarker.t - truth.t).squaredNorm();
            singleR += std::pow(angleDeg(boardFromMarker.R, truth.R), 2);
            ++singles;
        }
        reference->detect(view);
        const auto& exact = reference->boardPoses()[0];
        ASSERT_TRUE(exact.valid);
        fixedVsDouble =
            std::max(fixedVsDouble, (exact.boardToCamera.t - board.boardToCamera.t).norm());
    }
    const double boardRmsT = std::sqrt(boardT / views), boardRmsR = std::sqrt(boardR / views);
    const double singleRmsT = std::sqrt(singleT / singles),
                 singleRmsR = std::sqrt(singleR / singles);
    std::printf(
        "board pose RMS error %.2f mm / %.3f deg; single markers %.2f mm / %.3f deg (%d); "
        "fixed vs double %.4f mm\n",
        boardRmsT * 1000, boardRmsR, singleRmsT * 1000, singleRmsR, singles, fixedVsDouble * 1000);
    EXPECT_LT(boardRmsT, singleRmsT / 2);
    EXPECT_LT(boardRmsR, singleRmsR / 2);
    EXPECT_LT(boardRmsT, 0.002);
    EXPECT_LT(fixedVsDouble, 1e-5);
}

TEST(BoardPose, PartlyCoveredBoardStillHasAPose) {
    RenderedBoard scene;
    const marq::synth::BoardTexture texture(scene.layout);
    std::vector<float> scratch;
    std::vector<std::uint8_t> luma;
    const Pose truth = viewOf(4, 12);
    marq::synth::renderBoardView(texture, scene.camera, truth, 2, {}, 7, scratch, luma);
    // A hand over the left half of the picture.
    for (int y = 0; y < 480; ++y)
        for (int x = 0; x < 320; ++x) luma[static_cast<std::size_t>(y) * 640 + x] = 90;

    marq::track::TrackerConfig config;
    config.camera = scene.camera;
    config.boards = {scene.board};
    auto tracker = marq::track::createTracker(config);
    const auto found = tracker->detect({luma.data(), 640, 480, 640, 1});
    ASSERT_GE(found.size(), 1u);
    ASSERT_LE(found.size(), 6u);
    const auto& board = tracker->boardPoses()[0];
    ASSERT_TRUE(board.valid);
    EXPECT_EQ(board.markersUsed, static_cast<int>(found.size()));
    EXPECT_LT((board.boardToCamera.t - truth.t).norm(), 0.005);
    EXPECT_LT(angleDeg(board.boardToCamera.R, truth.R), 1.0);

    // Nothing of the board visible: an invalid pose, no stale one.
    std::fill(luma.begin(), luma.end(), 90);
    EXPECT_TRUE(tracker->detect({luma.data(), 640, 480, 640, 1}).empty());
    EXPECT_FALSE(tracker->boardPoses()[0].valid);
}

TEST(BoardPose, AllocatesNothingPerFrame) {
    RenderedBoard scene;
    const marq::synth::BoardTexture texture(scene.layout);
    std::vector<float> scratch;
    std::vector<std::uint8_t> luma;
    marq::synth::renderBoardView(texture, scene.camera, viewOf(5, 12), 2, {}, 7, scratch, luma);
    marq::track::TrackerConfig config;
    config.camera = scene.camera;
    config.boards = {scene.board};
    config.poseFilter.enabled = true;
    auto tracker = marq::track::createTracker(config);
    const marq::track::LumaView view{luma.data(), 640, 480, 640, 1};
    tracker->detect(view);
    marq::test::startCountingAllocations();
    int valid = 0;
    for (int i = 0; i < 5; ++i) {
        tracker->detect(view);
        valid += tracker->boardPoses()[0].valid ? 1 : 0;
    }
    EXPECT_EQ(marq::test::stopCountingAllocations(), 0);
    EXPECT_EQ(valid, 5);
}

}  // namespace
