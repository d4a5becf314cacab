// `marq synth --templates` as a user runs it: a clip of template markers
// (and a tag36h11 marker) is tracked by `marq track` with a board file
// naming the same .patt files and by `marq replay` with a configuration
// listing them (tracker.templates) and by `marq track --templates`: every fully visible marker with
// the id of the ground truth, corners within the library test's 0.15 px, and the board posed where
// the ground truth says. Bad options and files are reported with the file and what was expected.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "marq/base/error.h"
#include "marq/synth/board.h"
#include "support/patt_files.h"
#include "support/run_program.h"

namespace {

using ::testing::HasSubstr;
using Json = nlohmann::json;

const std::string kMarq = MARQ_BINARY;

/// The bound tests/synth/test_synth_template_markers.cpp holds the detector
/// to on template renders. The clip is rendered with 16 x 16 samples per
/// pixel, not 8 x 8: the orbit's first frame has the markers' horizontal
/// edges exactly along pixel rows, where 8 x 8 sampling alone moves them by
/// 0.12 px (measured on the tag and the template alike; 0.04 px at 16 x 16).
constexpr double kCornerTolerancePx = 0.15;

std::vector<Json> jsonLines(const std::string& text) {
    std::vector<Json> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        if (!line.empty()) lines.push_back(Json::parse(line));
    }
    return lines;
}

/// Compares one frame's detections with the ground truth's fully visible
/// markers: the same family and id, corners within the bound.
struct Comparison {
    int visible = 0, found = 0, templatesFound = 0, wrong = 0;
    double worstPx = 0;

    void frame(const Json& truth, const Json& detections, const std::string& where) {
        for (const Json& m : truth.at("markers")) {
            if (!m.at("fully_visible").get<bool>()) continue;
            ++visible;
            for (const Json& d : detections) {
                if (d.at("family") != m.at("family") || d.at("id") != m.at("id")) continue;
                ++found;
                if (m.at("family") == "template") ++templatesFound;
                for (int c = 0; c < 4; ++c) {
                    const double error = std::hypot(
                        d.at("corners")[c][0].get<double>() - m.at("corners")[c][0].get<double>(),
                        d.at("corners")[c][1].get<double>() - m.at("corners")[c][1].get<double>());
                    worstPx = std::max(worstPx, error);
                    EXPECT_LT(error, kCornerTolerancePx)
                        << where << " " << m.at("family") << " " << m.at("id") << " corner " << c;
                }
            }
        }
        // Nothing the truth does not hold (a wrong id, a pattern mistaken
        // for another).
        for (const Json& d : detections) {
            bool known = false;
            for (const Json& m : truth.at("markers"))
                known = known || (d.at("family") == m.at("family") && d.at("id") == m.at("id"));
            if (!known) {
                ++wrong;
                ADD_FAILURE() << where << ": " << d.at("family") << " " << d.at("id")
                              << " is not on the board";
            }
        }
    }
};

struct Clip {
    marq::testing::PattDirectory patterns{"marq_synth_cli"};
    std::filesystem::path video = patterns.dir / "clip.y4m";
    std::filesystem::path truthFile = patterns.dir / "clip.json";
    std::filesystem::path calibration = patterns.dir / "clip.calib.yaml";
    Json truth;
    marq::testing::ProgramResult render;

    Clip() {
        // Relative pattern paths, as a user types them in the directory.
        render = marq::testing::runProgram(
            {"/bin/sh", "-c",
             "cd '" + patterns.dir.string() + "' && exec '" + kMarq +
                 "' synth --out clip.y4m --templates f.patt,triangle.patt --tags 5 --width 400 "
                 "--height 300 --frames 8 --supersampling 16 --mono --seed 3"},
            {});
        if (render.exitCode == 0) truth = Json::parse(marq::testing::slurp(truthFile.string()));
    }
};

TEST(SynthCli, TemplateClipIsTrackedWithTheGroundTruthsIdsAndCorners) {
    if (!std::string(MARQ_EMULATOR).empty())
        GTEST_SKIP() << "renders 8 frames at 16x16 samples per pixel: minutes under qemu";
    const Clip clip;
    ASSERT_EQ(clip.render.exitCode, 0) << clip.render.err;

    // The ground truth names the families and ids a tracker reports: the
    // tag first, then the patterns 0 and 1 in the order given.
    const Json& board = clip.truth.at("board");
    ASSERT_EQ(board.size(), 3u);
    EXPECT_EQ(board[0].at("family"), "tag36h11");
    EXPECT_EQ(board[0].at("id"), 5);
    EXPECT_EQ(board[1].at("family"), "template");
    EXPECT_EQ(board[1].at("id"), 0);
    EXPECT_EQ(board[1].at("pattern"), "f.patt");
    EXPECT_EQ(board[2].at("id"), 1);
    EXPECT_EQ(board[2].at("pattern"), "triangle.patt");

    // A board file with the clip's layout (millimetres), the templates by
    // pattern file: marq track then reads them without a template option.
    std::ostringstream yaml;
    const double sizeMm = clip.truth.at("marker_size").get<double>() * 1000;
    yaml << "name: clip\nmarkers:\n";
    for (const Json& m : board) {
        yaml << "  - {";
        if (m.at("family") == "template")
            yaml << "pattern: " << m.at("pattern").get<std::string>();
        else
            yaml << "id: " << m.at("id") << ", family: tag36h11";
        yaml << ", size_mm: " << sizeMm << ", center: [" << m.at("centre")[0].get<double>() * 1000
             << ", " << m.at("centre")[1].get<double>() * 1000 << "]}\n";
    }
    const auto boardFile = clip.patterns.write("clip_board.yaml", yaml.str());
    const auto tracked =
        marq::testing::runProgram({kMarq, "track", "--json", "--board", boardFile.string(),
                                   "--calib", clip.calibration.string(), clip.video.string()});
    ASSERT_EQ(tracked.exitCode, 0) << tracked.err;
    const auto lines = jsonLines(tracked.out);
    const Json& frames = clip.truth.at("frames");
    ASSERT_EQ(lines.size(), frames.size());

    Comparison comparison;
    int boardsPosed = 0;
    double worstMm = 0, worstDeg = 0;
    for (std::size_t f = 0; f < frames.size(); ++f) {
        const std::string where = "marq track frame " + std::to_string(f);
        comparison.frame(frames[f], lines[f].at("markers"), where);
        const Json& pose = lines[f].at("boards")[0];
        if (!pose.contains("t")) continue;
        ++boardsPosed;
        const Json& truthPose = frames[f].at("board_to_camera");
        marq::Mat3 R, trueR;
        marq::Vec3 t, trueT;
        for (int i = 0; i < 9; ++i) {
            R(i / 3, i % 3) = pose.at("R")[i].get<double>();
            trueR(i / 3, i % 3) = truthPose.at("R")[i].get<double>();
        }
        for (int i = 0; i < 3; ++i) {
            t(i) = pose.at("t")[i].get<double>();
            trueT(i) = truthPose.at("t")[i].get<double>();
        }
        worstMm = std::max(worstMm, (t - trueT).norm() * 1000);
        worstDeg = std::max(
            worstDeg, Eigen::AngleAxisd(R.transpose() * trueR).angle() * 180 / std::numbers::pi);
    }
    std::printf(
        "marq track: %d of %d fully visible markers (%d templates), worst corner %.3f px; "
        "board posed in %d frames, worst %.2f mm / %.3f deg\n",
        comparison.found, comparison.visible, comparison.templatesFound, comparison.worstPx,
        boardsPosed, worstMm, worstDeg);
    EXPECT_EQ(comparison.found, comparison.visible);
    EXPECT_GE(comparison.templatesFound, 8);
    EXPECT_GE(boardsPosed, static_cast<int>(frames.size()) - 1);
    EXPECT_LT(worstMm, 1.0);
    EXPECT_LT(worstDeg, 0.3);

    // marq replay with a configuration listing the same files in the same
    // order (tracker.templates): the same ids.
    const auto config = clip.patterns.write(
        "replay.yaml",
        "source:\n  path: clip.y4m\ncamera:\n  calibration: clip.calib.yaml\n"
        "tracker:\n  families: [tag36h11]\n  templates: [f.patt, triangle.patt]\n");
    const auto detections = clip.patterns.dir / "detections.jsonl";
    const auto replayed =
        marq::testing::runProgram({kMarq, "replay", "--config", config.string(), "--no-compose",
                                   "--detections", detections.string()});
    ASSERT_EQ(replayed.exitCode, 0) << replayed.err;
    const auto replayLines = jsonLines(marq::testing::slurp(detections.string()));
    ASSERT_EQ(replayLines.size(), frames.size());
    Comparison viaConfig;
    for (std::size_t f = 0; f < frames.size(); ++f)
        viaConfig.frame(frames[f], replayLines[f].at("markers"),
                        "marq replay frame " + std::to_string(f));
    std::printf("marq replay: %d of %d fully visible markers (%d templates)\n", viaConfig.found,
                viaConfig.visible, viaConfig.templatesFound);
    EXPECT_EQ(viaConfig.found, viaConfig.visible);
    EXPECT_EQ(viaConfig.templatesFound, comparison.templatesFound);

    // marq track --templates with the same files in the same order, no
    // board: the same ids again.
    const auto byOption =
        marq::testing::runProgram({"/bin/sh", "-c",
                                   "cd '" + clip.patterns.dir.string() + "' && exec '" + kMarq +
                                       "' track --json --templates f.patt,triangle.patt clip.y4m"},
                                  {});
    ASSERT_EQ(byOption.exitCode, 0) << byOption.err;
    const auto optionLines = jsonLines(byOption.out);
    ASSERT_EQ(optionLines.size(), frames.size());
    Comparison viaOption;
    for (std::size_t f = 0; f < frames.size(); ++f)
        viaOption.frame(frames[f], optionLines[f].at("markers"),
                        "marq track --templates frame " + std::to_string(f));
    std::printf("marq track --templates: %d of %d fully visible markers (%d templates)\n",
                viaOption.found, viaOption.visible, viaOption.templatesFound);
    EXPECT_EQ(viaOption.found, viaOption.visible);
    EXPECT_EQ(viaOption.templatesFound, comparison.templatesFound);
}

TEST(SynthCli, BadTemplateOptionsAndFilesAreReported) {
    const marq::testing::PattDirectory patterns("marq_synth_cli_bad");
    const std::string out = (patterns.dir / "x.y4m").string();
    auto synth = [&](const std::vector<std::string>& extra) {
        std::vector<std::string> args{kMarq, "synth",   "--out", out,        "--frames",
                                      "1",   "--width", "64",    "--height", "64"};
        args.insert(args.end(), extra.begin(), extra.end());
        return marq::testing::runProgram(args);
    };
    const std::string missing = (patterns.dir / "missing.patt").string();
    auto result = synth({"--templates", missing});
    EXPECT_EQ(result.exitCode, 1);
    EXPECT_THAT(result.err, HasSubstr("cannot open template pattern " + missing));
    const auto broken = patterns.write("broken.patt", "1 2 3\n");
    result = synth({"--templates", patterns.letterF.string() + "," + broken.string()});
    EXPECT_EQ(result.exitCode, 1);
    EXPECT_THAT(result.err, HasSubstr(broken.string() + ":1: expected 16 grey levels per row"));
    // Nothing is left behind by a refused run.
    EXPECT_FALSE(std::filesystem::exists(out));
    result = synth({"--templates", patterns.letterF.string() + ","});
    EXPECT_EQ(result.exitCode, 2);
    EXPECT_THAT(result.err,
                HasSubstr("--templates expects a .patt file before and after each ','"));
    // marq track takes the same list and names a missing pattern before
    // it reads any input.
    result = marq::testing::runProgram({kMarq, "track", "--templates", missing, out});
    EXPECT_EQ(result.exitCode, 1);
    EXPECT_THAT(result.err, HasSubstr("cannot open template pattern " + missing));
    result = marq::testing::runProgram({kMarq, "track", "--templates", ",", out});
    EXPECT_EQ(result.exitCode, 2);
    EXPECT_THAT(
        result.err,
        HasSubstr("marq track: --templates expects a .patt file before and after each ','"));
    result = synth({"--templates", patterns.letterF.string() + "," + patterns.letterF.string()});
    EXPECT_EQ(result.exitCode, 1);
    EXPECT_THAT(result.err,
                HasSubstr("template pattern " + patterns.letterF.string() + " is given twice"));
    result = synth({"--tags", "3,x"});
    EXPECT_EQ(result.exitCode, 2);
    EXPECT_THAT(result.err, HasSubstr("--tags expects tag36h11 ids 0..586, got 'x'"));
    result = synth({"--tags", "3,3"});
    EXPECT_EQ(result.exitCode, 1);
    EXPECT_THAT(result.err, HasSubstr("tag36h11 marker 3 is given twice"));
    result = marq::testing::runProgram({kMarq, "synth", "--help"});
    EXPECT_EQ(result.exitCode, 0);
    EXPECT_THAT(result.out, HasSubstr("--templates A.patt,B.patt,..."));
    EXPECT_THAT(result.out, HasSubstr("--tags ID,ID,..."));
}

TEST(SynthBoardLayout, DefaultIdsGiveTheDefaultBoard) {
    // The demo video and the test videos keep their bytes.
    const auto mixed = marq::synth::mixedBoardLayout(0.08, {0, 7, 42, 123}, {});
    const auto fixed = marq::synth::defaultBoardLayout(0.08);
    ASSERT_EQ(mixed.markers.size(), fixed.markers.size());
    for (std::size_t i = 0; i < mixed.markers.size(); ++i) {
        EXPECT_EQ(mixed.markers[i].id, fixed.markers[i].id);
        EXPECT_EQ(mixed.markers[i].centre, fixed.markers[i].centre);
        EXPECT_TRUE(mixed.markers[i].patternFile.empty());
    }
    EXPECT_EQ(mixed.paperWidthM, fixed.paperWidthM);
    EXPECT_EQ(mixed.paperHeightM, fixed.paperHeightM);
    // Three markers: two columns, the templates after the tag, ids 0, 1.
    const auto three = marq::synth::mixedBoardLayout(0.05, {9}, {"a.patt", "b.patt"});
    ASSERT_EQ(three.markers.size(), 3u);
    EXPECT_EQ(three.markers[1].id, 0);
    EXPECT_EQ(three.markers[2].id, 1);
    EXPECT_EQ(three.markers[2].patternFile, "b.patt");
    EXPECT_NEAR(three.markers[0].centre.x(), -0.04, 1e-12);
    EXPECT_NEAR(three.markers[0].centre.y(), 0.04, 1e-12);
    EXPECT_NEAR(three.markers[2].centre.y(), -0.04, 1e-12);
    EXPECT_THROW(marq::synth::mixedBoardLayout(0.05, {}, {}), marq::Error);
}

}  // namespace
