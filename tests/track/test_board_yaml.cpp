// YAML board files: the YAML twin of ARToolKitPlus's markerboard sample
// reads to the same corners and gives the same board pose as the .cfg, and
// every kind of bad file is reported at its file and line.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "artk_samples.h"
#include "marq/base/error.h"
#include "marq/track/board.h"
#include "marq/track/tracker.h"
#include "support/scratch_dir.h"

namespace {

using marq::track::Board;
using marq::track::MarkerFamily;
using marq::track::PoseArithmetic;

const std::filesystem::path kYamlBoard =
    std::filesystem::path(MARQ_TEST_DATA_DIR) / "boards/markerboard_480-499.yaml";

using marq::test::artkCamera;
using marq::test::artkLuma;
using marq::test::artkSample;

TEST(YamlBoardFile, ReadsCentresAndCornersInMillimetres) {
    const Board board = marq::track::loadMarkerBoard(kYamlBoard, 1.0);
    EXPECT_EQ(board.name, "markerboard");
    ASSERT_EQ(board.markers.size(), 20u);
    ASSERT_TRUE(board.family.has_value());
    EXPECT_EQ(*board.family, MarkerFamily::ArtkSimpleThin);
    for (const auto& m : board.markers) {
        ASSERT_TRUE(m.family.has_value());
        EXPECT_EQ(*m.family, MarkerFamily::ArtkSimpleThin);
    }
    // 481 by centre (-50, 75) and size 40; 480 by its corners.
    const auto& c = board.markers[1].corners;
    EXPECT_EQ(board.markers[1].id, 481);
    EXPECT_NEAR(c[0].x(), -0.070, 1e-12);
    EXPECT_NEAR(c[0].y(), 0.055, 1e-12);
    EXPECT_NEAR(c[2].x(), -0.030, 1e-12);
    EXPECT_NEAR(c[2].y(), 0.095, 1e-12);
    EXPECT_NEAR(board.markers[0].corners[3].x(), -0.120, 1e-12);
    EXPECT_NEAR(board.markers[0].corners[3].y(), 0.095, 1e-12);
    EXPECT_EQ(c[0].z(), 0);
}

TEST(YamlBoardFile, MatchesTheARToolKitPlusCfgCornerForCorner) {
    const auto cfg = artkSample("markerboard_480-499.cfg");
    if (!std::filesystem::exists(cfg)) GTEST_SKIP() << "ARToolKitPlus samples not present";
    const Board fromCfg = marq::track::loadMarkerBoard(cfg, 0.001);
    const Board fromYaml = marq::track::loadMarkerBoard(kYamlBoard, 0.001);
    ASSERT_EQ(fromCfg.markers.size(), fromYaml.markers.size());
    for (std::size_t m = 0; m < fromCfg.markers.size(); ++m) {
        EXPECT_EQ(fromCfg.markers[m].id, fromYaml.markers[m].id);
        for (int c = 0; c < 4; ++c) {
            EXPECT_LT((fromCfg.markers[m].corners[c] - fromYaml.markers[m].corners[c]).norm(),
                      1e-12)
                << "marker " << fromCfg.markers[m].id << " corner " << c;
        }
    }
}

TEST(YamlBoardFile, GivesTheSameBoardPoseAsTheCfg) {
    const auto sample = artkLuma("markerboard_480-499.raw");
    if (!sample) GTEST_SKIP() << "ARToolKitPlus samples not present";
    const std::vector<std::uint8_t>& luma = *sample;
    ASSERT_EQ(luma.size(), 320U * 240U);
    for (PoseArithmetic arithmetic : {PoseArithmetic::FixedPoint, PoseArithmetic::Double}) {
        marq::track::TrackerConfig config;
        config.families = {MarkerFamily::ArtkSimpleThin};
        config.camera = artkCamera();
        config.poseArithmetic = arithmetic;
        config.boards = {marq::track::loadMarkerBoard(artkSample("markerboard_480-499.cfg"), 0.001),
                         marq::track::loadMarkerBoard(kYamlBoard, 0.001)};
        auto tracker = marq::track::createTracker(config);
        tracker->detect({luma.data(), 320, 240, 320, 1});
        const auto poses = tracker->boardPoses();
        ASSERT_EQ(poses.size(), 2u);
        ASSERT_TRUE(poses[0].valid);
        ASSERT_TRUE(poses[1].valid);
        EXPECT_GE(poses[1].markersUsed, 10);
        EXPECT_EQ(poses[0].markersUsed, poses[1].markersUsed);
        EXPECT_LT((poses[0].boardToCamera.t - poses[1].boardToCamera.t).norm(), 1e-9);
        EXPECT_LT((poses[0].boardToCamera.R - poses[1].boardToCamera.R).norm(), 1e-9);
        EXPECT_NEAR(poses[0].reprojectionErrorPx, poses[1].reprojectionErrorPx, 1e-9);
    }
}

TEST(YamlBoardFile, OnlyDetectionsOfTheMarkersFamilyCount) {
    // The same ids in another family must not pose the board.
    const auto path = marq::testing::scratchDirectory() / "marq_test_board_family.yaml";
    std::ofstream(path) << "markers:\n"
                           "  - {id: 1, family: tag36h11, size_mm: 40, center: [0, 0]}\n";
    Board board = marq::track::loadMarkerBoard(path, 0.001);
    marq::track::BoardEstimator estimator(board);
    marq::CameraModel camera{640, 480, 600, 600, 319.5, 239.5, {}};
    marq::track::Detection d;
    d.id = 1;
    d.corners = {marq::Vec2(300, 260), marq::Vec2(340, 260), marq::Vec2(340, 220),
                 marq::Vec2(300, 220)};
    d.family = MarkerFamily::Tag25h9;
    EXPECT_FALSE(estimator.estimate({&d, 1}, camera, PoseArithmetic::Double).valid);
    d.family = MarkerFamily::Tag36h11;
    const auto pose = estimator.estimate({&d, 1}, camera, PoseArithmetic::Double);
    ASSERT_TRUE(pose.valid);
    // 40 mm seen 40 px wide at f = 600: 0.6 m away.
    EXPECT_NEAR(pose.boardToCamera.t.z(), 0.6, 1e-6);
}

TEST(YamlBoardFile, RejectsBadFilesWithFileAndLine) {
    auto expectError = [](const std::string& text, const std::string& expected) {
        const auto path = marq::testing::scratchDirectory() / "marq_test_board_bad.yaml";
        std::ofstream(path) << text;
        try {
            marq::track::loadMarkerBoard(path, 0.001);
            ADD_FAILURE() << "accepted: " << text;
        } catch (const marq::Error& e) {
            const std::string message = e.what();
            EXPECT_EQ(message.rfind(path.string() + expected, 0), 0u)
                << "got: " << message << "\nexpected: " << path.string() << expected;
        }
    };
    const std::string head = "name: b\nfamily: tag36h11\nmarkers:\n";
    // Missing fields.
    expectError(head + "  - {size_mm: 40, center: [0, 0]}\n", ":4: markers[0] needs 'id'");
    expectError(head + "  - id: 3\n    center: [0, 0]\n", ":4: markers[0] needs 'size_mm'");
    expectError(head + "  - id: 3\n    size_mm: 40\n",
                ":4: markers[0] needs 'center' (with 'size_mm') or 'corners'");
    expectError("markers:\n  - {id: 3, size_mm: 40, center: [0, 0]}\n",
                ":2: markers[0] needs 'family' (or the board a default 'family')");
    expectError("name: b\n", ":1: the board needs 'markers'");
    // Wrong types.
    expectError(head + "  - id: 3\n    size_mm: big\n    center: [0, 0]\n",
                ":5: 'markers[0].size_mm' must be a number");
    expectError(head + "  - id: three\n    size_mm: 40\n    center: [0, 0]\n",
                ":4: 'markers[0].id' must be an integer");
    expectError(head + "  - id: 3\n    size_mm: 40\n    center: [0, zero]\n",
                ":6: 'markers[0].center' must be a list of 2 numbers");
    expectError(head + "  - id: 3\n    corners: [[0, 0, 0], [1, 0, 0], [1, 1, 0]]\n",
                ":5: 'markers[0].corners' must be a list of 4 corners [x, y, z]");
    expectError(head + "  - id: 3\n    corners: [[0, 0, 0], [1, 0], [1, 1, 0], [0, 1, 0]]\n",
                ":5: 'markers[0].corners[1]' must be a list of 3 numbers");
    expectError(head + "  - id: 3\n    size_mm: -4\n    center: [0, 0]\n",
                ":5: 'markers[0].size_mm' must be positive");
    expectError("name: b\nfamily: tag36h11\nmarkers: 3\n",
                ":3: 'markers' must be a non-empty list");
    // Duplicate id (in one family; the same id in another family is another marker).
    expectError(head + "  - {id: 3, size_mm: 40, center: [0, 0]}\n" +
                    "  - {id: 4, size_mm: 40, center: [50, 0]}\n" +
                    "  - {id: 3, size_mm: 40, center: [100, 0]}\n",
                ":6: marker tag36h11 3 appears twice (first on line 4)");
    // Unknown family and unknown keys.
    expectError(head + "  - {id: 3, family: tag99h1, size_mm: 40, center: [0, 0]}\n",
                ":4: unknown marker family 'tag99h1'");
    expectError("family: hiro\nmarkers: []\n", ":1: unknown marker family 'hiro'");
    expectError(head + "  - {id: 3, size: 40, center: [0, 0]}\n",
                ":4: unknown key 'size' in markers[0]");
    // Contradictions and syntax.
    expectError(head + "  - id: 3\n    size_mm: 40\n    center: [0, 0]\n    corners: []\n",
                ":7: markers[0] has both 'center' and 'corners'; give one");
    expectError(head + "  - id: 3\n    size_mm: 30\n" +
                    "    corners: [[0, 0, 0], [40, 0, 0], [40, 40, 0], [0, 40, 0]]\n",
                ":5: 'markers[0].size_mm' is 30");
    expectError(head + "  - {id: 3, size_mm: 40, center: [0, 0]\n", ":5: YAML syntax error");
}

TEST(YamlBoardFile, OtherExtensionsAreARToolKitFiles) {
    const auto path = marq::testing::scratchDirectory() / "marq_test_board_ext.dat";
    std::ofstream(path) << "1\n7\n40\n0 0\n1 0 0 10\n0 1 0 0\n0 0 1 0\n";
    const Board board = marq::track::loadMarkerBoard(path, 0.001);
    ASSERT_EQ(board.markers.size(), 1u);
    EXPECT_FALSE(board.markers[0].family.has_value());
    EXPECT_NEAR(board.markers[0].corners[0].x(), -0.010, 1e-12);
}

}  // namespace
