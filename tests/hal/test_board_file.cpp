// Board files: the project's boards load; bad files are rejected with the
// file, the line and the reason.
#include <gtest/gtest.h>
#include <linux/input-event-codes.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "marq/base/error.h"
#include "marq/hal/board.h"

using namespace marq::hal;

namespace {

const std::filesystem::path kBoards =
    std::filesystem::path(MARQ_TEST_DATA_DIR) / "../../bsp/boards";

std::filesystem::path writeBoard(const std::string& name, const std::string& text) {
    const auto path = std::filesystem::path(::testing::TempDir()) / (name + ".yaml");
    std::ofstream(path) << text;
    return path;
}

std::string errorOf(const std::filesystem::path& file) {
    try {
        loadBoardFile(file);
    } catch (const marq::Error& e) {
        return e.what();
    }
    return "(loaded without error)";
}

const char* kGood = R"(board: test
description: a test board
camera: {source: v4l2, device: /dev/video0, width: 640, height: 480, fps: 30}
display: {device: /dev/dri/card0, width: 800, height: 480}
calibration: calib/test.yaml
gpio:
  chip: gpiochip0
  lines:
    door:
      offset: 3
      direction: input
      active_low: true
      bias: pull-up
      debounce_ms: 20
      pin: header pin 11
    lamp:
      line: GPIO27
      direction: output
      safe: inactive
input:
  keys_device: keys
  touch_device: touch
  soft_keys: {left: KEY_F1, right: KEY_F2}
  keys: {KEY_UP: up, KEY_ENTER: select, KEY_0: digit0}
  touch: {width: 800, height: 480, soft_key_bar: 0.1}
)";

}  // namespace

TEST(BoardFile, ParsesEveryField) {
    const auto file = writeBoard("good", kGood);
    const BoardFile b = loadBoardFile(file);
    EXPECT_EQ(b.name, "test");
    ASSERT_TRUE(b.camera);
    EXPECT_EQ(b.camera->device, "/dev/video0");
    EXPECT_EQ(b.camera->fps, 30);
    ASSERT_TRUE(b.display);
    EXPECT_EQ(b.display->width, 800);
    EXPECT_EQ(b.calibration, file.parent_path() / "calib/test.yaml");
    ASSERT_EQ(b.lines.size(), 2u);
    const LineSpec& door = b.line("door");
    EXPECT_EQ(door.chip, "gpiochip0");
    EXPECT_EQ(door.offset, 3u);
    EXPECT_EQ(door.direction, LineDirection::Input);
    EXPECT_TRUE(door.activeLow);
    EXPECT_EQ(door.bias, LineBias::PullUp);
    EXPECT_EQ(door.debounceNs, 20'000'000);
    EXPECT_EQ(door.description, "header pin 11");
    const LineSpec& lamp = b.line("lamp");
    EXPECT_EQ(lamp.lineName, "GPIO27");
    EXPECT_FALSE(lamp.offset);
    EXPECT_EQ(lamp.direction, LineDirection::Output);
    EXPECT_FALSE(lamp.safeValue);
    EXPECT_EQ(b.input.keys.action(KEY_F1), UiAction::Cancel);
    EXPECT_EQ(b.input.keys.action(KEY_F2), UiAction::Confirm);
    EXPECT_EQ(b.input.keys.action(KEY_0), UiAction::Digit0);
    EXPECT_EQ(b.input.touch.screenHeight, 480);
    EXPECT_DOUBLE_EQ(b.input.touch.softKeyBar, 0.1);
    EXPECT_THROW(b.line("window"), marq::Error);
}

TEST(BoardFile, ProjectBoardsLoad) {
    int boards = 0;
    for (const auto& entry : std::filesystem::directory_iterator(kBoards)) {
        if (entry.path().extension() != ".yaml") continue;
        SCOPED_TRACE(entry.path().string());
        const BoardFile b = loadBoardFile(entry.path());
        EXPECT_FALSE(b.name.empty());
        EXPECT_TRUE(b.camera);
        EXPECT_TRUE(b.display);
        EXPECT_FALSE(b.lines.empty());
        EXPECT_FALSE(b.input.keys.empty());
        for (const auto& l : b.lines)
            EXPECT_FALSE(l.description.empty()) << l.name << " has no pin";
        ++boards;
    }
    EXPECT_EQ(boards, 3);  // emulated QEMU board, Raspberry Pi 4, Raspberry Pi 5
}

struct BadBoard {
    const char* name;
    const char* text;
    int line;
    const char* reason;
};

class BadBoardFile : public ::testing::TestWithParam<BadBoard> {};

TEST_P(BadBoardFile, RejectedWithFileLineAndReason) {
    const BadBoard& bad = GetParam();
    const auto file = writeBoard(bad.name, bad.text);
    const std::string error = errorOf(file);
    EXPECT_NE(error.find(file.string() + ":" + std::to_string(bad.line) + ": "), std::string::npos)
        << error;
    EXPECT_NE(error.find(bad.reason), std::string::npos) << error;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadBoardFile,
    ::testing::Values(
        BadBoard{"syntax", "board: x\ngpio: [\n", 3, "YAML syntax error"},
        BadBoard{"no_name", "description: x\n", 1, "needs 'board'"},
        BadBoard{"unknown_key", "board: x\nkamera: {}\n", 2, "unknown key 'kamera'"},
        BadBoard{"camera_source", "board: x\ncamera:\n  source: usb\n  width: 1\n  height: 1\n", 3,
                 "camera.source must be 'v4l2' or 'libcamera'"},
        BadBoard{"camera_width", "board: x\ncamera: {source: libcamera, width: -4, height: 2}\n", 2,
                 "'camera.width' must be a positive integer"},
        BadBoard{"v4l2_device", "board: x\ncamera: {source: v4l2, width: 4, height: 2}\n", 2,
                 "needs camera.device"},
        BadBoard{"offset_no_chip",
                 "board: x\ngpio:\n  lines:\n    a:\n      offset: 1\n      direction: input\n", 5,
                 "an offset needs a chip"},
        BadBoard{"offset_and_line",
                 "board: x\ngpio:\n  chip: c\n  lines:\n    a:\n      offset: 1\n      line: L\n"
                 "      direction: input\n",
                 7, "not both"},
        BadBoard{"no_direction", "board: x\ngpio:\n  chip: c\n  lines:\n    a: {offset: 1}\n", 5,
                 "needs 'direction'"},
        BadBoard{"bad_direction",
                 "board: x\ngpio:\n  chip: c\n  lines:\n    a: {offset: 1, direction: both}\n", 5,
                 "direction must be 'input' or 'output'"},
        BadBoard{"output_no_safe",
                 "board: x\ngpio:\n  chip: c\n  lines:\n    relay:\n      offset: 1\n"
                 "      direction: output\n",
                 6, "an output needs 'safe: active' or 'safe: inactive'"},
        BadBoard{"safe_on_input",
                 "board: x\ngpio:\n  chip: c\n  lines:\n    a:\n      offset: 1\n"
                 "      direction: input\n      safe: active\n",
                 8, "'safe' is for outputs"},
        BadBoard{"debounce_on_output",
                 "board: x\ngpio:\n  chip: c\n  lines:\n    a:\n      offset: 1\n"
                 "      direction: output\n      safe: inactive\n      debounce_ms: 5\n",
                 9, "debounce_ms is for inputs"},
        BadBoard{"debounce_range",
                 "board: x\ngpio:\n  chip: c\n  lines:\n    a:\n      offset: 1\n"
                 "      direction: input\n      debounce_ms: 5000\n",
                 8, "debounce_ms must be 0..1000"},
        BadBoard{"bad_bias",
                 "board: x\ngpio:\n  chip: c\n  lines:\n    a:\n      offset: 1\n"
                 "      direction: input\n      bias: pull-sideways\n",
                 8, "bias must be as-is, disabled, pull-up or pull-down"},
        BadBoard{"duplicate_line_name",
                 "board: x\ngpio:\n  chip: c\n  lines:\n    a: {offset: 1, direction: input}\n"
                 "    a: {offset: 2, direction: input}\n",
                 6, "appears twice"},
        BadBoard{"same_line_twice",
                 "board: x\ngpio:\n  chip: c\n  lines:\n    a: {offset: 1, direction: input}\n"
                 "    b: {offset: 1, direction: input}\n",
                 6, "'a' and 'b' are the same line"},
        BadBoard{"unknown_line_key",
                 "board: x\ngpio:\n  chip: c\n  lines:\n    a: {offset: 1, direction: input, "
                 "invert: true}\n",
                 5, "unknown key 'invert' in gpio line 'a'"},
        BadBoard{"unknown_key_name", "board: x\ninput:\n  keys: {KEY_BANANA: up}\n", 3,
                 "unknown key 'KEY_BANANA'"},
        BadBoard{"unknown_action", "board: x\ninput:\n  keys:\n    KEY_UP: jump\n", 4,
                 "unknown action 'jump'"},
        BadBoard{"key_twice",
                 "board: x\ninput:\n  soft_keys: {left: KEY_F1, right: KEY_F2}\n  keys:\n"
                 "    KEY_F1: up\n",
                 5, "KEY_F1 is mapped twice"},
        BadBoard{"soft_key_convention",
                 "board: x\ninput:\n  soft_keys: {left: KEY_F1, right: KEY_F2}\n  keys:\n"
                 "    KEY_ENTER: confirm\n",
                 5, "belongs to the soft keys"},
        BadBoard{"same_soft_keys", "board: x\ninput:\n  soft_keys: {left: KEY_F1, right: KEY_F1}\n",
                 3, "both KEY_F1"},
        BadBoard{"touch_without_size", "board: x\ninput:\n  touch_device: ts\n", 3,
                 "needs input.touch"},
        BadBoard{"soft_key_bar",
                 "board: x\ninput:\n  touch: {width: 10, height: 10, soft_key_bar: 0.9}\n", 3,
                 "soft_key_bar must be 0..0.5"}),
    [](const ::testing::TestParamInfo<BadBoard>& p) { return std::string(p.param.name); });

TEST(BoardFile, MissingFileIsNamed) {
    const std::string error = errorOf("/nonexistent/board.yaml");
    EXPECT_EQ(error, "/nonexistent/board.yaml: cannot open board file");
}
