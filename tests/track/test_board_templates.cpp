// Boards with classic ARToolKit template markers: YAML board files name them
// by pattern file or by id, ARToolKit's .cfg by pattern file; on rendered
// views a template board, an id board and a mixed board are posed alike
// against ground truth, the ids follow the tracker's template list, and bad
// entries are reported at their file and line.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "marq/base/error.h"
#include "marq/synth/board.h"
#include "marq/synth/camera_path.h"
#include "marq/track/board.h"
#include "marq/track/tracker.h"
#include "support/patt_files.h"

namespace {

using marq::Pose;
using marq::Vec3;
using marq::track::Board;
using marq::track::MarkerFamily;
using marq::track::PoseArithmetic;

double angleDeg(const marq::Mat3& a, const marq::Mat3& b) {
    return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / std::numbers::pi;
}

/// 2 x 2 markers of 5 cm, 8 cm apart: tag36h11 3 and 8 on top, the F and
/// the triangle below.
marq::synth::BoardLayout mixedLayout(const marq::testing::PattDirectory& patterns) {
    marq::synth::BoardLayout layout;
    layout.markerSizeM = 0.05;
    layout.markers = {{3, Vec3(-0.04, 0.04, 0)},
                      {8, Vec3(0.04, 0.04, 0)},
                      {0, Vec3(-0.04, -0.04, 0), patterns.letterF.string()},
                      {1, Vec3(0.04, -0.04, 0), patterns.triangle.string()}};
    layout.paperWidthM = 0.18;
    layout.paperHeightM = 0.18;
    return layout;
}

/// The board files of that layout: the tags, the templates (by pattern
/// file), both; in millimetres, markers by centre.
struct BoardFiles {
    std::filesystem::path tags, templates, mixed;
    explicit BoardFiles(const marq::testing::PattDirectory& patterns) {
        const std::string tagLines =
            "  - {id: 3, family: tag36h11, size_mm: 50, center: [-40, 40]}\n"
            "  - {id: 8, family: tag36h11, size_mm: 50, center: [40, 40]}\n";
        // Relative to the board file, as a user writes them.
        const std::string templateLines =
            "  - {pattern: f.patt, size_mm: 50, center: [-40, -40]}\n"
            "  - {pattern: triangle.patt, family: template, size_mm: 50, center: [40, -40]}\n";
        tags = patterns.write("tags.yaml", "name: tags\nmarkers:\n" + tagLines);
        templates = patterns.write("templates.yaml", "name: templates\nmarkers:\n" + templateLines);
        mixed = patterns.write("mixed.yaml", "name: mixed\nmarkers:\n" + tagLines + templateLines);
    }
};

/// Views 41..47 cm away, up to 33 degrees off the board's normal, rolled.
Pose viewOf(int i, int count) {
    const double a = -0.7 + 1.4 * i / (count - 1);
    const Vec3 position(0.3 * std::sin(a), -0.12 + 0.08 * std::cos(3 * a),
                        0.33 + 0.08 * std::cos(a));
    return marq::synth::lookAt(position, Vec3(0.005, -0.005, 0), 0.3 * a);
}

TEST(TemplateBoard, YamlPatternEntriesGetTheTrackersIds) {
    const marq::testing::PattDirectory patterns("marq_board_ids");
    const BoardFiles files(patterns);
    Board board = marq::track::loadMarkerBoard(files.mixed, 0.001);
    ASSERT_EQ(board.markers.size(), 4u);
    EXPECT_FALSE(board.family.has_value());  // two families
    EXPECT_EQ(board.markers[2].family, MarkerFamily::Template);
    EXPECT_EQ(board.markers[2].id, -1);  // until the tracker's list is known
    EXPECT_EQ(std::filesystem::path(board.markers[2].patternFile), patterns.letterF);
    EXPECT_NEAR(board.markers[3].corners[0].x(), 0.015, 1e-12);
    EXPECT_NEAR(board.markers[3].corners[0].y(), -0.065, 1e-12);

    // Without a template list the board's patterns make it, in board order.
    std::vector<Board> boards{board};
    std::vector<std::string> templateFiles;
    marq::track::assignPatternIds(boards, templateFiles);
    ASSERT_EQ(templateFiles.size(), 2u);
    EXPECT_EQ(boards[0].markers[2].id, 0);
    EXPECT_EQ(boards[0].markers[3].id, 1);
    // A configured list wins: the triangle first, reached by another path.
    boards = {board};
    templateFiles = {(patterns.dir / "." / "triangle.patt").string()};
    marq::track::assignPatternIds(boards, templateFiles);
    ASSERT_EQ(templateFiles.size(), 2u);
    EXPECT_EQ(boards[0].markers[3].id, 0);
    EXPECT_EQ(boards[0].markers[2].id, 1);
    EXPECT_EQ(std::filesystem::path(templateFiles[1]), patterns.letterF);
    EXPECT_EQ(boards[0].markers[0].id, 3);  // id markers keep theirs
}

TEST(TemplateBoard, PosedAsAccuratelyAsAnIdBoardOnRenderedViews) {
    const marq::testing::PattDirectory patterns("marq_board_pose");
    const BoardFiles files(patterns);
    const marq::synth::BoardLayout layout = mixedLayout(patterns);
    const marq::synth::BoardTexture texture(layout);
    const marq::CameraModel camera{640, 480, 600, 600, 319.5, 239.5, {}};
    marq::synth::Effects effects;
    effects.noiseSigma = 3;
    effects.blurSigma = 0.5;

    // The tracker's template list in the reverse of the renderer's order:
    // the boards' pattern entries must follow the tracker, not the picture.
    marq::track::TrackerConfig config;
    config.camera = camera;
    config.families = {MarkerFamily::Tag36h11, MarkerFamily::Template};
    config.templateFiles = {patterns.triangle.string(), patterns.letterF.string()};
    config.boards = {marq::track::loadMarkerBoard(files.tags, 0.001),
                     marq::track::loadMarkerBoard(files.templates, 0.001),
                     marq::track::loadMarkerBoard(files.mixed, 0.001)};
    auto tracker = marq::track::createTracker(config);
    config.poseArithmetic = PoseArithmetic::Double;
    auto reference = marq::track::createTracker(config);

    const int views = 8;
    const char* names[3] = {"tags", "templates", "mixed"};
    double sumT[3] = {}, sumR[3] = {}, fixedVsDouble = 0;
    std::vector<float> scratch;
    std::vector<std::uint8_t> luma;
    for (int i = 0; i < views; ++i) {
        const Pose truth = viewOf(i, views);
        marq::synth::renderBoardView(texture, camera, truth, 4, effects, 40 + i, scratch, luma);
        const marq::track::LumaView view{luma.data(), 640, 480, 640, 1};
        const auto found = tracker->detect(view);
        ASSERT_EQ(found.size(), 4u) << "view " << i;
        int templates = 0;
        for (const auto& d : found) {
            if (d.family != MarkerFamily::Template) continue;
            ++templates;
            // The F is the tracker's pattern 1, the triangle its 0.
            const bool isF = d.id == 1;
            const Vec3 centre = isF ? Vec3(-0.04, -0.04, 0) : Vec3(0.04, -0.04, 0);
            const Vec3 p = truth.apply(centre);
            const double u = 600 * p.x() / p.z() + 319.5, v = 600 * p.y() / p.z() + 239.5;
            const marq::Vec2 middle =
                (d.corners[0] + d.corners[1] + d.corners[2] + d.corners[3]) / 4;
            EXPECT_LT(std::hypot(middle.x() - u, middle.y() - v), 3.0)
                << "view " << i << ": template id " << d.id << " is not where its pattern is";
        }
        EXPECT_EQ(templates, 2) << "view " << i;
        const auto poses = tracker->boardPoses();
        reference->detect(view);
        const auto exact = reference->boardPoses();
        ASSERT_EQ(poses.size(), 3u);
        for (int b = 0; b < 3; ++b) {
            ASSERT_TRUE(poses[b].valid) << names[b] << " view " << i;
            EXPECT_EQ(poses[b].markersUsed, b == 2 ? 4 : 2) << names[b] << " view " << i;
            sumT[b] += (poses[b].boardToCamera.t - truth.t).squaredNorm();
            sumR[b] += std::pow(angleDeg(poses[b].boardToCamera.R, truth.R), 2);
            ASSERT_TRUE(exact[b].valid);
            fixedVsDouble = std::max(fixedVsDouble,
                                     (exact[b].boardToCamera.t - poses[b].boardToCamera.t).norm());
        }
    }
    double rmsT[3], rmsR[3];
    for (int b = 0; b < 3; ++b) {
        rmsT[b] = std::sqrt(sumT[b] / views);
        rmsR[b] = std::sqrt(sumR[b] / views);
        std::printf("%-9s board: pose RMS error %.3f mm / %.3f deg over %d views\n", names[b],
                    rmsT[b] * 1000, rmsR[b], views);
    }
    std::printf("fixed point vs double: %.5f mm\n", fixedVsDouble * 1000);
    // Two template markers pose their board as well as two tag36h11 markers
    // (corner accuracy is alike); all four together at least as well.
    EXPECT_LT(rmsT[1], 2 * rmsT[0] + 0.0002);
    EXPECT_LT(rmsR[1], 2 * rmsR[0] + 0.02);
    EXPECT_LT(rmsT[2], std::max(rmsT[0], rmsT[1]) + 0.0001);
    for (int b = 0; b < 3; ++b) {
        EXPECT_LT(rmsT[b], 0.002) << names[b];
        EXPECT_LT(rmsR[b], 0.3) << names[b];
    }
    EXPECT_LT(fixedVsDouble, 1e-5);
}

TEST(TemplateBoard, ARToolKitCfgNamesPatternFiles) {
    const marq::testing::PattDirectory patterns("marq_board_cfg");
    const BoardFiles files(patterns);
    // ARToolKit's multi-marker format: a pattern file where an id marker
    // has its id; the same board as mixed.yaml.
    const auto cfg = patterns.write("mixed.cfg",
                                    "# tags and templates\n4\n"
                                    "3\n50.0\n0.0 0.0\n1 0 0 -40\n0 1 0 40\n0 0 1 0\n"
                                    "8\n50.0\n0.0 0.0\n1 0 0 40\n0 1 0 40\n0 0 1 0\n"
                                    "f.patt\n50.0\n0.0 0.0\n1 0 0 -40\n0 1 0 -40\n0 0 1 0\n"
                                    "triangle.patt\n50.0\n0.0 0.0\n1 0 0 40\n0 1 0 -40\n0 0 1 0\n");
    const Board fromCfg = marq::track::loadMarkerBoard(cfg, 0.001);
    const Board fromYaml = marq::track::loadMarkerBoard(files.mixed, 0.001);
    ASSERT_EQ(fromCfg.markers.size(), 4u);
    for (std::size_t m = 0; m < 4; ++m) {
        EXPECT_EQ(fromCfg.markers[m].id, fromYaml.markers[m].id);
        EXPECT_EQ(fromCfg.markers[m].patternFile, fromYaml.markers[m].patternFile);
        for (int c = 0; c < 4; ++c)
            EXPECT_LT((fromCfg.markers[m].corners[c] - fromYaml.markers[m].corners[c]).norm(),
                      1e-12);
    }
    EXPECT_FALSE(fromCfg.markers[0].family.has_value());  // .cfg ids name no family
    EXPECT_EQ(fromCfg.markers[2].family, MarkerFamily::Template);

    // Posed from a rendered view through a tracker given no template list:
    // the board brings its patterns.
    const marq::synth::BoardLayout layout = mixedLayout(patterns);
    const marq::synth::BoardTexture texture(layout);
    const marq::CameraModel camera{640, 480, 600, 600, 319.5, 239.5, {}};
    std::vector<float> scratch;
    std::vector<std::uint8_t> luma;
    const Pose truth = viewOf(2, 5);
    marq::synth::renderBoardView(texture, camera, truth, 4, {}, 1, scratch, luma);
    marq::track::TrackerConfig config;
    config.camera = camera;
    config.boards = {fromCfg};
    auto tracker = marq::track::createTracker(config);
    const auto found = tracker->detect({luma.data(), 640, 480, 640, 1});
    EXPECT_EQ(found.size(), 4u);
    const auto& pose = tracker->boardPoses()[0];
    ASSERT_TRUE(pose.valid);
    EXPECT_EQ(pose.markersUsed, 4);
    EXPECT_LT((pose.boardToCamera.t - truth.t).norm(), 0.002);
    EXPECT_LT(angleDeg(pose.boardToCamera.R, truth.R), 0.3);
}

TEST(TemplateBoard, BadEntriesAreReportedWithFileAndLine) {
    const marq::testing::PattDirectory patterns("marq_board_bad");
    const auto broken = patterns.write("broken.patt", "1 2 3\n");
    auto expectError = [&](const std::string& name, const std::string& text,
                           const std::string& expected) {
        const auto path = patterns.write(name, text);
        try {
            marq::track::loadMarkerBoard(path, 0.001);
            ADD_FAILURE() << "accepted: " << text;
        } catch (const marq::Error& e) {
            const std::string message = e.what();
            EXPECT_EQ(message.rfind(path.string() + expected, 0), 0u)
                << "got: " << message << "\nexpected: " << path.string() << expected;
        }
    };
    const std::string head =
        "name: b\nmarkers:\n  - {id: 3, family: tag36h11, size_mm: 40, center: [0, 0]}\n";
    expectError("missing.yaml",
                head + "  - pattern: nowhere.patt\n    size_mm: 40\n    center: [50, 0]\n",
                ":4: 'markers[1].pattern': cannot open template pattern " +
                    (patterns.dir / "nowhere.patt").string());
    // A broken pattern: the board's line and the pattern's.
    expectError(
        "broken.yaml", head + "  - {pattern: broken.patt, size_mm: 40, center: [50, 0]}\n",
        ":4: 'markers[1].pattern': " + broken.string() + ":1: expected 16 grey levels per row");
    expectError("both.yaml", head + "  - {id: 0, pattern: f.patt, size_mm: 40, center: [50, 0]}\n",
                ":4: markers[1] has both 'id' and 'pattern'; give one");
    expectError("family.yaml",
                head + "  - {pattern: f.patt, family: tag25h9, size_mm: 40, center: [50, 0]}\n",
                ":4: markers[1] has a 'pattern', so its family is 'template'");
    expectError("twice.yaml",
                head + "  - {pattern: f.patt, size_mm: 40, center: [50, 0]}\n" +
                    "  - {pattern: f.patt, size_mm: 40, center: [100, 0]}\n",
                ":5: pattern f.patt appears twice (first on line 4)");
    expectError("twice_by_id.yaml",
                head + "  - {id: 0, family: template, size_mm: 40, center: [50, 0]}\n" +
                    "  - {id: 0, family: template, size_mm: 40, center: [100, 0]}\n",
                ":5: marker template 0 appears twice (first on line 4)");
    expectError("unknown_family.yaml",
                head + "  - {id: 0, family: templates, size_mm: 40, center: [50, 0]}\n",
                ":4: unknown marker family 'templates' (known: tag36h11, tag36h10, tag25h9, "
                "tag16h5, artk-simple, artk-simple-thin, artk-bch, template)");
    // ARToolKit's format: the pattern's line.
    const std::string one = "50\n0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n";
    expectError("missing.cfg", "1\n# the pattern\nnowhere.patt\n" + one,
                ":3: expected a marker id or a pattern file, got 'nowhere.patt': cannot open "
                "template pattern " +
                    (patterns.dir / "nowhere.patt").string());
    expectError("broken.cfg", "1\nbroken.patt\n" + one,
                ":2: expected a marker id or a pattern file, got 'broken.patt': " +
                    broken.string() + ":1: expected 16 grey levels per row");
    expectError("twice.cfg", "2\nf.patt\n" + one + "./f.patt\n" + one,
                ":8: pattern ./f.patt appears twice");
    expectError("negative.cfg", "1\n-2\n" + one,
                ":2: expected a marker id (0 or more) or a pattern file, got '-2'");

    // A template marker by id needs that many patterns in the tracker.
    const auto byId = patterns.write(
        "by_id.yaml",
        "name: by_id\nmarkers:\n  - {id: 1, family: template, size_mm: 40, center: [0, 0]}\n");
    marq::track::TrackerConfig config;
    config.camera = marq::CameraModel{640, 480, 600, 600, 319.5, 239.5, {}};
    config.families = {MarkerFamily::Template};
    config.templateFiles = {patterns.letterF.string()};
    config.boards = {marq::track::loadMarkerBoard(byId, 0.001)};
    EXPECT_THAT([&] { marq::track::createTracker(config); },
                ::testing::ThrowsMessage<marq::Error>(::testing::HasSubstr(
                    "board 'by_id': template marker 1 has no pattern (the tracker has 1 template "
                    "files, tracker.templates)")));
    config.templateFiles.push_back(patterns.triangle.string());
    EXPECT_NO_THROW(marq::track::createTracker(config));
    // One pattern by file and by id in one board: the same marker twice.
    const auto both = patterns.write("both_ways.yaml",
                                     "name: both_ways\nmarkers:\n"
                                     "  - {id: 0, family: template, size_mm: 40, center: [0, 0]}\n"
                                     "  - {pattern: f.patt, size_mm: 40, center: [50, 0]}\n");
    config.boards = {marq::track::loadMarkerBoard(both, 0.001)};
    EXPECT_THAT([&] { marq::track::createTracker(config); },
                ::testing::ThrowsMessage<marq::Error>(
                    ::testing::HasSubstr("board 'both_ways': template marker 0 (")));
}

}  // namespace
