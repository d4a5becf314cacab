// Keys and touch through the frame loop to the widget layer: recorded evdev
// events (what the emulated board's uinput keyboard and touch screen send)
// go through the emulated board's real key map (bsp/boards/emulated-qemu.yaml)
// and the app's mapping onto UiKeys; the frame loop hands them to the UI at
// its application update, and the composited picture shows the focus, the
// turned ring and the toggled map; nothing is allocated in frames with keys.
// Also the `input:` configuration key and its errors.
#include <gtest/gtest.h>
#include <linux/input.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "marq/app/config.h"
#include "marq/app/frame_loop.h"
#include "marq/app/pipeline.h"
#include "marq/app/ui_input.h"
#include "marq/base/error.h"
#include "marq/hal/board.h"
#include "support/alloc_counter.h"

namespace marq::app {
namespace {

const std::filesystem::path kGenerated = MARQ_GENERATED_DIR;
const std::filesystem::path kBoard = std::filesystem::path(MARQ_TEST_DATA_DIR) / ".." / ".." /
                                     "bsp" / "boards" / "emulated-qemu.yaml";

constexpr const char* kUi = R"(<Ui>
  <Layout width="320" height="240">
    <Button id="map" x="250" y="4" width="60" height="20" size="12" text="Map" key="home" action="toggle:mapview"/>
    <Button id="help" x="250" y="30" width="60" height="20" size="12" text="Help" action="dialog:help"/>
    <Button id="photo" x="250" y="56" width="60" height="20" size="12" text="Photo" action="photo-mode"/>
    <Panel id="mapview" x="20" y="20" width="200" height="140" color="#204020" visible="false"/>
    <Ring id="inventory" x="160" y="200" rx="90" ry="14" radius="13" size="11">
      <Item text="Lens"/>
      <Item text="Cam"/>
      <Item text="Key"/>
      <Item text="Note"/>
    </Ring>
    <Dialog name="help" x="40" y="50" width="240" height="120" color="#202040e0">
      <Button id="back" x="8" y="90" width="80" height="22" size="12" text="Back" key="cancel" action="close"/>
    </Dialog>
  </Layout>
</Ui>
)";

std::filesystem::path writeFile(const std::string& name, const std::string& body) {
    const auto dir = kGenerated / "ui_input";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / name) << body;
    return dir / name;
}

std::uint16_t code(const char* name) {
    const auto c = hal::keyCodeByName(name);
    if (!c) throw Error(std::string("no key ") + name);
    return *c;
}

/// One frame's evdev events, as a keyboard sends them: press (1), optional
/// autorepeats (2), release (0), each closed by SYN_REPORT.
class Recording {
public:
    Recording& key(const char* name, int repeats = 0) {
        const std::uint16_t c = code(name);
        add(EV_KEY, c, 1);
        for (int i = 0; i < repeats; ++i) add(EV_KEY, c, 2);
        add(EV_KEY, c, 0);
        return *this;
    }
    /// A short touch at screen position (x, y): multitouch protocol B.
    Recording& tap(int x, int y) {
        add(EV_ABS, ABS_MT_SLOT, 0, false);
        add(EV_ABS, ABS_MT_TRACKING_ID, 7, false);
        add(EV_ABS, ABS_MT_POSITION_X, x, false);
        add(EV_ABS, ABS_MT_POSITION_Y, y);
        add(EV_ABS, ABS_MT_TRACKING_ID, -1);
        return *this;
    }
    std::vector<hal::RawInputEvent> events;

private:
    void add(std::uint16_t type, std::uint16_t c, std::int32_t value, bool sync = true) {
        nowNs_ += 20'000'000;
        events.push_back({nowNs_, type, c, value});
        if (sync) events.push_back({nowNs_, EV_SYN, SYN_REPORT, 0});
    }
    std::int64_t nowNs_ = 1'000'000'000;
};

/// Plays recorded frames of evdev events through a real key map, one
/// frame's worth per take(): what EvdevUiInput does with a device's reads.
class RecordedInput final : public UiInputSource {
public:
    RecordedInput(const hal::BoardFile& board, std::vector<Recording> frames)
        : mapper_(board.input.keys, board.input.touch), frames_(std::move(frames)) {
        mapper_.setPictureSize(320, 240);
    }
    void take(std::vector<gfx::ui::UiInput>& out) override {
        if (next_ < frames_.size()) {
            for (const hal::RawInputEvent& e : frames_[next_].events) mapper_.feed(e, out);
        }
        ++next_;
    }

private:
    UiInputMapper mapper_;
    std::vector<Recording> frames_;
    std::size_t next_ = 0;
};

PipelineConfig uiConfig(const std::string& extra) {
    const auto ui = writeFile("input.xml", kUi);
    const auto file =
        writeFile("input.yaml", "source:\n  path: " + (kGenerated / "small.y4m").string() +
                                    "\n  loop: true\nui: " + ui.string() + "\n" + extra);
    return loadPipelineConfig(file);
}

constexpr gfx::Xrgb kFocus = gfx::rgb(0xFF, 0xC0, 0x00);
constexpr gfx::Xrgb kBorder = gfx::rgb(0xA0, 0xA0, 0xB0);
constexpr gfx::Xrgb kMap = gfx::rgb(0x20, 0x40, 0x20);

TEST(UiInputApp, BoardKeysDriveTheUiThroughTheFrameLoop) {
    const hal::BoardFile board = hal::loadBoardFile(kBoard);
    Pipeline pipeline = buildPipeline(uiConfig(""));
    ASSERT_NE(pipeline.ui, nullptr);
    gfx::ui::Screen& ui = *pipeline.ui;

    std::vector<Recording> frames(12);
    // Frames 0-2: nothing (warm-up). Then one or more keys per frame.
    frames[3].key("KEY_DOWN");                  // focus: map
    frames[4].key("KEY_RIGHT", 1);              // the ring turns twice (one autorepeat)
    frames[5].key("KEY_ENTER");                 // map: toggle:mapview -> shown
    frames[6].key("KEY_HOME");                  // bound to map: hidden again
    frames[7].key("KEY_DOWN").key("KEY_DOWN");  // photo
    frames[8].key("KEY_ENTER", 3);              // photo-mode, once despite the repeats
    frames[9].key("KEY_DOWN").key("KEY_F2");    // ring focused; the right soft key picks
    frames[10].tap(1120, 220);                  // touch (1280x800) on photo (320x240)
    frames[11].key("KEY_UP").key("KEY_ENTER").key("KEY_F1");  // help opens, F1 cancels it
    RecordedInput input(board, frames);

    RunStats stats(64);
    FrameLoop loop(*pipeline.source, *pipeline.tracker, pipeline.compositor.get(), nullptr, stats);
    loop.setUi(&ui);
    loop.setInput(&input);
    std::vector<gfx::ui::UiEvent> events;
    events.reserve(64);
    std::vector<int> eventFrames;
    eventFrames.reserve(64);
    int frame = 0;
    loop.setUiEventObserver([&](std::span<const gfx::ui::UiEvent> happened) {
        for (const auto& e : happened) {
            events.push_back(e);
            eventFrames.push_back(frame);
        }
    });
    const auto run = [&] {
        EXPECT_TRUE(loop.runFrame());
        ++frame;
        return pipeline.compositor->finish();
    };

    gfx::FramebufferView picture;
    for (int i = 0; i < 3; ++i) picture = run();
    EXPECT_EQ(picture.at(250, 4), kBorder);
    EXPECT_EQ(ui.focusedId(), "");
    // Input comes first in a frame, so frame 3's own picture shows the focus.
    picture = run();
    EXPECT_EQ(ui.focusedId(), "map");
    EXPECT_EQ(picture.at(250, 4), kFocus);

    long allocations = 0;
    test::startCountingAllocations();
    picture = run();  // frame 4
    allocations += test::stopCountingAllocations();
    EXPECT_EQ(ui.ringSelection("inventory"), 2);
    EXPECT_EQ(ui.ringSelectedItem("inventory"), "Key");

    test::startCountingAllocations();
    picture = run();  // frame 5
    allocations += test::stopCountingAllocations();
    EXPECT_EQ(picture.at(100, 100), kMap);

    test::startCountingAllocations();
    picture = run();  // frame 6
    allocations += test::stopCountingAllocations();
    EXPECT_NE(picture.at(100, 100), kMap);
    EXPECT_EQ(ui.focusedId(), "map");

    test::startCountingAllocations();
    for (int i = 7; i <= 10; ++i) picture = run();
    allocations += test::stopCountingAllocations();
    EXPECT_EQ(allocations, 0) << "frames 4-10 with keys and a tap";
    EXPECT_EQ(ui.focusedId(), "photo");  // the tap
    EXPECT_EQ(picture.at(250, 56), kFocus);
    EXPECT_EQ(picture.at(250, 4), kBorder);

    run();  // frame 11: opens and cancels the dialog (opening one allocates its widgets)
    EXPECT_FALSE(ui.dialogOpen());
    EXPECT_EQ(ui.focusedId(), "help");

    using Kind = gfx::ui::UiEvent::Kind;
    ASSERT_EQ(events.size(), 4U);
    EXPECT_EQ(events[0].kind, Kind::Action);
    EXPECT_EQ(events[0].name, "photo-mode");
    EXPECT_EQ(eventFrames[0], 8);
    EXPECT_EQ(events[1].kind, Kind::Picked);
    EXPECT_EQ(events[1].widget, "inventory");
    EXPECT_EQ(events[1].name, "Key");
    EXPECT_EQ(events[2].kind, Kind::Action);
    EXPECT_EQ(events[2].widget, "photo");
    EXPECT_EQ(events[3].kind, Kind::Closed);
    EXPECT_EQ(events[3].widget, "help");
}

TEST(UiInputApp, TheInputKeyNeedsABoardAUiAndWaitsForItsDevices) {
    const std::string board = "input:\n  board: " + kBoard.string() + "\n";
    const PipelineConfig config = uiConfig(board + "  devices: [/nonexistent/event9]\n");
    ASSERT_TRUE(config.input.board.has_value());
    EXPECT_EQ(config.input.devices, std::vector<std::string>{"/nonexistent/event9"});
    // A device that is not there (a keypad unplugged at boot) is waited
    // for: the pipeline runs, and the input says what it waits for.
    {
        const EvdevUiInput input(hal::loadBoardFile(kBoard), config.input.devices, 640, 480);
        EXPECT_EQ(input.describe(), "waiting for /nonexistent/event9");
        EXPECT_NO_THROW(buildPipeline(config));
    }
    // One that is there but is no evdev device cannot become one by waiting.
    PipelineConfig notEvdev = config;
    notEvdev.input.devices = {"/dev/null"};
    try {
        buildPipeline(notEvdev);
        FAIL() << "a device that is not evdev was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("/dev/null: EVIOCGNAME (not an evdev device?)"),
                  std::string::npos)
            << e.what();
    }

    PipelineConfig noUi = config;
    noUi.ui.reset();
    try {
        buildPipeline(noUi);
        FAIL() << "input without a UI was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("needs 'ui: FILE'"), std::string::npos) << e.what();
    }

    try {
        uiConfig("input:\n  devices: [/dev/input/event0]\n");
        FAIL() << "input without a board was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("input needs 'board'"), std::string::npos) << e.what();
    }
    try {
        uiConfig(board + "  keymap: x\n");
        FAIL() << "an unknown key was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("input.yaml:7:"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace marq::app
