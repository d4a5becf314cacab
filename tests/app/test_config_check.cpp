// marqd --check's core (app/config_check.h): a file is read as marqd reads
// it, then everything it refers to is loaded, each problem reported at the
// configuration's own line; no camera, display or network is touched.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "marq/app/config_check.h"

namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::StartsWith;

const std::filesystem::path kData = MARQ_TEST_DATA_DIR;

std::filesystem::path writeConfig(const std::string& name, const std::string& text) {
    const auto dir = std::filesystem::path(::testing::TempDir()) / "marq_config_check";
    std::filesystem::create_directories(dir);
    const auto path = dir / name;
    std::ofstream(path) << text;
    return path;
}

// Names devices that do not exist: --check must not open them.
TEST(ConfigCheck, AGoodFileWithEveryReferenceLoadsWithoutDevices) {
    const auto file = writeConfig("good.yaml",
                                  "source:\n"
                                  "  type: v4l2\n"
                                  "  device: /dev/marq-no-such-camera\n"
                                  "camera:\n"
                                  "  calibration: " +
                                      (kData / "calib/opencv_logitech.yaml").string() +
                                      "\n"
                                      "tracker:\n"
                                      "  marker_size: 0.05\n"
                                      "  boards: [" +
                                      (kData / "boards/markerboard_480-499.yaml").string() +
                                      "]\n"
                                      "compositor:\n"
                                      "  backend: software\n"
                                      "scene: " +
                                      (kData / "scenes/markers.xml").string() +
                                      "\n"
                                      "ui: " +
                                      (kData / "ui/handheld.xml").string() + "\n");
    const marq::app::ConfigCheck check = marq::app::checkPipelineConfig(file);
    EXPECT_THAT(check.errors, IsEmpty());
    EXPECT_EQ(check.summary, "source v4l2, tracker marq, compositor software");
}

TEST(ConfigCheck, AFileThatDoesNotReadHasItsOneError) {
    const auto file = writeConfig("typo.yaml", "source:\n  type: y4m\n  pth: a.y4m\n");
    const marq::app::ConfigCheck check = marq::app::checkPipelineConfig(file);
    ASSERT_EQ(check.errors.size(), 1u);
    EXPECT_THAT(check.errors[0], StartsWith(file.string() + ":3: unknown key 'pth'"));
}

// Every missing or broken reference is reported, each at its key's line.
TEST(ConfigCheck, EveryBrokenReferenceIsReportedAtItsLine) {
    const auto file = writeConfig("broken.yaml",
                                  "source:\n"
                                  "  type: y4m\n"
                                  "  path: no-such-video.y4m\n"
                                  "camera:\n"
                                  "  calibration: " +
                                      (kData / "calib/bad_negative_fx.yaml").string() +
                                      "\n"
                                      "tracker:\n"
                                      "  families: [template]\n"
                                      "compositor:\n"
                                      "  backend: vulkan\n"
                                      "scene: no-such-scene.xml\n"
                                      "ui: no-such-ui.xml\n"
                                      "input:\n"
                                      "  board: no-such-board.yaml\n");
    const marq::app::ConfigCheck check = marq::app::checkPipelineConfig(file);
    const std::string at = file.string() + ":";
    ASSERT_EQ(check.errors.size(), 7u) << ::testing::PrintToString(check.errors);
    EXPECT_THAT(check.errors[0], StartsWith(at + "3: source.path: no such file"));
    EXPECT_THAT(check.errors[1], StartsWith(at + "5: camera.calibration: "));
    EXPECT_THAT(check.errors[1], HasSubstr("bad_negative_fx.yaml"));
    EXPECT_THAT(check.errors[2], StartsWith(at + "6: tracker: "));
    EXPECT_THAT(check.errors[2], HasSubstr("template files"));
    EXPECT_THAT(check.errors[3], StartsWith(at + "9: compositor.backend: 'vulkan' is not in"));
    EXPECT_THAT(check.errors[4], StartsWith(at + "10: scene: "));
    EXPECT_THAT(check.errors[5], StartsWith(at + "11: ui: "));
    EXPECT_THAT(check.errors[6], StartsWith(at + "13: input.board: "));
}

TEST(ConfigCheck, TheDemoNeedsNoFileAndAutoNoCamera) {
    for (const char* type : {"demo", "auto"}) {
        const auto file = writeConfig(std::string(type) + ".yaml",
                                      std::string("source:\n  type: ") + type + "\n");
        EXPECT_THAT(marq::app::checkPipelineConfig(file).errors, IsEmpty()) << type;
    }
}

TEST(ConfigCheck, AnOutputNeedsTheCompositor) {
    const auto file = writeConfig("no-compose.yaml",
                                  "source:\n  type: demo\ncompositor:\n  enabled: false\n"
                                  "output: out.y4m\n");
    EXPECT_THAT(marq::app::checkPipelineConfig(file).errors,
                ElementsAre(StartsWith(file.string() + ":5: output: an output was requested")));
}

}  // namespace
