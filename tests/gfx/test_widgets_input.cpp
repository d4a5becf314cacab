// Keys and taps driving the widget layer (docs/widgets.md, "Input"): focus
// through buttons and rings in file order, the ring turned and picked, the
// buttons' built-in and application actions, bindings to soft keys and
// Home, taps, the layer's pixels following, bad action attributes, and no
// allocation while keys are pressed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "marq/base/error.h"
#include "marq/gfx/ui.h"
#include "support/alloc_counter.h"
#include "support/scratch_dir.h"

namespace marq::gfx::ui {
namespace {

// Button, Panel and Ring colours as the layer stores them (opaque, so
// premultiplied is the same).
constexpr std::uint32_t kFocus = 0xFFFFC000U;
constexpr std::uint32_t kBorder = 0xFFA0A0B0U;
constexpr std::uint32_t kMapColor = 0xFF204020U;

constexpr const char* kFile = R"(<Ui>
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
      <Label x="8" y="6" size="15" text="Point at a marker"/>
      <Button id="back" x="8" y="90" width="80" height="22" size="12" text="Back" key="cancel" action="close"/>
      <Button id="ok" x="150" y="90" width="80" height="22" size="12" text="OK" key="confirm" action="understood close" focused="true"/>
    </Dialog>
    <Dialog name="note" x="40" y="50" width="240" height="120">
      <Label x="8" y="6" size="15" text="{text}"/>
    </Dialog>
  </Layout>
</Ui>
)";

std::filesystem::path writeUi(const std::string& name, const std::string& body) {
    const auto dir = marq::testing::scratchDirectory() / "marq_ui_input";
    std::filesystem::create_directories(dir);
    auto path = dir / name;
    std::ofstream(path) << body;
    return path;
}

std::unique_ptr<Screen> load() {
    ScreenOptions options;
    options.width = 320;
    options.height = 240;
    auto screen = Screen::load(writeUi("input.xml", kFile), options);
    screen->draw();
    return screen;
}

std::vector<UiEvent> press(Screen& screen, std::initializer_list<UiKey> keys, bool repeat = false) {
    std::vector<UiInput> inputs;
    for (const UiKey k : keys) inputs.push_back({k, repeat, 0, 0});
    const auto events = screen.handleInput(inputs);
    std::vector<UiEvent> out(events.begin(), events.end());
    screen.draw();
    return out;
}

// The top-left border pixel of a button at (x, y).
std::uint32_t borderAt(const Screen& screen, int x, int y) { return screen.layer().pixel(x, y); }

std::vector<std::uint32_t> pixelsIn(const Screen& screen, const Rect& r) {
    std::vector<std::uint32_t> out;
    for (int y = r.y; y < r.bottom(); ++y) {
        for (int x = r.x; x < r.right(); ++x) out.push_back(screen.layer().pixel(x, y));
    }
    return out;
}

const Rect kRingArea{40, 170, 240, 60};

TEST(UiInput, UpAndDownMoveTheFocusThroughButtonsAndRingsInFileOrder) {
    auto screen = load();
    EXPECT_EQ(screen->focusedId(), "");  // nothing is marked focused="true"
    EXPECT_EQ(borderAt(*screen, 250, 4), kBorder);
    const auto ringBefore = pixelsIn(*screen, kRingArea);

    press(*screen, {UiKey::Down});
    EXPECT_EQ(screen->focusedId(), "map");
    EXPECT_EQ(borderAt(*screen, 250, 4), kFocus);
    EXPECT_EQ(borderAt(*screen, 251, 5), kFocus);  // 2 px when focused
    press(*screen, {UiKey::Down});
    EXPECT_EQ(screen->focusedId(), "help");
    EXPECT_EQ(borderAt(*screen, 250, 4), kBorder);
    EXPECT_NE(borderAt(*screen, 251, 5), kFocus);
    EXPECT_EQ(borderAt(*screen, 250, 30), kFocus);
    press(*screen, {UiKey::Down});
    EXPECT_EQ(screen->focusedId(), "photo");
    // The hidden panel is skipped; the ring takes the focus and draws it.
    press(*screen, {UiKey::Down});
    EXPECT_EQ(screen->focusedId(), "inventory");
    EXPECT_EQ(borderAt(*screen, 250, 56), kBorder);
    EXPECT_NE(pixelsIn(*screen, kRingArea), ringBefore);
    // The focused ring's front bubble has a 3 px outline (2 px unfocused):
    // 15 px below the bubble's centre (200 + 14) it is fully inked only now.
    const int outline = 200 + 14 + 15;
    EXPECT_GE(screen->layer().pixel(160, outline) >> 24, 250U);
    EXPECT_EQ(screen->layer().pixel(160, outline) & 0xFFU, 0U);  // #ffc000: no blue
    press(*screen, {UiKey::Down});                               // wraps
    EXPECT_EQ(screen->focusedId(), "map");
    EXPECT_LT(screen->layer().pixel(160, outline) >> 24, 200U);
    EXPECT_EQ(pixelsIn(*screen, kRingArea), ringBefore);  // unfocused again: as before
    press(*screen, {UiKey::Up});
    EXPECT_EQ(screen->focusedId(), "inventory");
    press(*screen, {UiKey::Up, UiKey::Up}, /*repeat=*/true);  // a held key moves on
    EXPECT_EQ(screen->focusedId(), "help");
}

TEST(UiInput, LeftAndRightTurnTheRingAndSelectPicksItsItem) {
    auto screen = load();
    const auto before = pixelsIn(*screen, kRingArea);
    // No ring focused: left and right still turn the layout's ring.
    press(*screen, {UiKey::Right});
    EXPECT_EQ(screen->ringSelection("inventory"), 1);
    EXPECT_EQ(screen->ringSelectedItem("inventory"), "Cam");
    const auto turned = pixelsIn(*screen, kRingArea);
    EXPECT_NE(turned, before);
    press(*screen, {UiKey::Right, UiKey::Right}, /*repeat=*/true);
    EXPECT_EQ(screen->ringSelection("inventory"), 3);
    press(*screen, {UiKey::Right});
    EXPECT_EQ(screen->ringSelection("inventory"), 0);  // a whole turn
    EXPECT_EQ(pixelsIn(*screen, kRingArea), before);
    press(*screen, {UiKey::Left});
    EXPECT_EQ(screen->ringSelectedItem("inventory"), "Note");

    // Select with the ring focused picks the front item.
    screen->setFocused("inventory", true);
    const auto picked = press(*screen, {UiKey::Select});
    ASSERT_EQ(picked.size(), 1U);
    EXPECT_EQ(picked[0].kind, UiEvent::Kind::Picked);
    EXPECT_EQ(picked[0].widget, "inventory");
    EXPECT_EQ(picked[0].name, "Note");
    EXPECT_EQ(picked[0].item, 3);
    // A held Select fires once.
    EXPECT_TRUE(press(*screen, {UiKey::Select}, /*repeat=*/true).empty());
    // Confirm (the right soft key) confirms the selection too.
    ASSERT_EQ(press(*screen, {UiKey::Confirm}).size(), 1U);
}

TEST(UiInput, ButtonsRunTheirActions) {
    auto screen = load();
    EXPECT_EQ(screen->layer().pixel(100, 100), 0U);
    // map: toggle:mapview, also bound to Home wherever the focus is.
    press(*screen, {UiKey::Down});
    EXPECT_TRUE(press(*screen, {UiKey::Select}).empty());
    EXPECT_EQ(screen->layer().pixel(100, 100), kMapColor);
    press(*screen, {UiKey::Down, UiKey::Down});  // photo
    press(*screen, {UiKey::Home});
    EXPECT_EQ(screen->layer().pixel(100, 100), 0U);
    EXPECT_EQ(screen->focusedId(), "map");  // a bound key takes the focus to its button

    // photo: an application action.
    press(*screen, {UiKey::Up});
    const auto photo = press(*screen, {UiKey::Up, UiKey::Select});
    ASSERT_EQ(photo.size(), 1U);
    EXPECT_EQ(photo[0].kind, UiEvent::Kind::Action);
    EXPECT_EQ(photo[0].widget, "photo");
    EXPECT_EQ(photo[0].name, "photo-mode");

    // help: opens the dialog; its marked button has the focus, the layout's
    // waits under it, keys reach only the dialog.
    press(*screen, {UiKey::Up, UiKey::Select});
    ASSERT_TRUE(screen->dialogOpen());
    EXPECT_EQ(screen->focusedId(), "ok");
    EXPECT_EQ(borderAt(*screen, 40 + 150, 50 + 90), kFocus);
    EXPECT_EQ(borderAt(*screen, 250, 30), kBorder);  // help is no longer highlighted
    press(*screen, {UiKey::Down});
    EXPECT_EQ(screen->focusedId(), "back");
    press(*screen, {UiKey::Down});
    EXPECT_EQ(screen->focusedId(), "ok");
    EXPECT_TRUE(press(*screen, {UiKey::Home}).empty());  // the map button is under the dialog
    EXPECT_TRUE(screen->dialogOpen());

    // The right soft key fires the button bound to it: its action, then close.
    const auto confirmed = press(*screen, {UiKey::Confirm});
    ASSERT_EQ(confirmed.size(), 2U);
    EXPECT_EQ(confirmed[0].kind, UiEvent::Kind::Action);
    EXPECT_EQ(confirmed[0].widget, "ok");
    EXPECT_EQ(confirmed[0].name, "understood");
    EXPECT_EQ(confirmed[1].kind, UiEvent::Kind::Closed);
    EXPECT_EQ(confirmed[1].widget, "help");
    EXPECT_FALSE(screen->dialogOpen());
    EXPECT_EQ(screen->focusedId(), "help");  // back where it was
    EXPECT_EQ(borderAt(*screen, 250, 30), kFocus);
    EXPECT_EQ(screen->layer().pixel(40 + 120, 50 + 60), 0U);  // the dialog is gone

    // The left soft key fires "back" (close) in the dialog; outside one,
    // Cancel does nothing.
    press(*screen, {UiKey::Select});
    ASSERT_TRUE(screen->dialogOpen());
    const auto cancelled = press(*screen, {UiKey::Cancel});
    ASSERT_EQ(cancelled.size(), 1U);
    EXPECT_EQ(cancelled[0].kind, UiEvent::Kind::Closed);
    EXPECT_FALSE(screen->dialogOpen());
    EXPECT_TRUE(press(*screen, {UiKey::Cancel}).empty());

    // A dialog the application opened with values closes with Cancel too.
    const std::pair<std::string_view, std::string_view> values[] = {{"text", "Hello"}};
    screen->showDialog("note", values);
    EXPECT_EQ(screen->focusedId(), "");
    const auto closed = press(*screen, {UiKey::Cancel});
    ASSERT_EQ(closed.size(), 1U);
    EXPECT_EQ(closed[0].widget, "note");
    EXPECT_EQ(screen->focusedId(), "help");
}

TEST(UiInput, TapsPressButtonsAndPickRingBubbles) {
    auto screen = load();
    const auto photo = screen->handleInput(std::vector<UiInput>{{UiKey::Tap, false, 280, 66}});
    ASSERT_EQ(photo.size(), 1U);
    EXPECT_EQ(photo[0].name, "photo-mode");
    EXPECT_EQ(screen->focusedId(), "photo");
    // The bubble left of centre (slot 1 of 4 at the ellipse's left end)
    // comes to the front and is picked.
    const auto picked = screen->handleInput(std::vector<UiInput>{{UiKey::Tap, false, 70, 200}});
    ASSERT_EQ(picked.size(), 1U);
    EXPECT_EQ(picked[0].kind, UiEvent::Kind::Picked);
    EXPECT_EQ(picked[0].name, "Cam");
    EXPECT_EQ(screen->ringSelection("inventory"), 1);
    EXPECT_EQ(screen->focusedId(), "inventory");
    // Nothing there: nothing happens.
    EXPECT_TRUE(screen->handleInput(std::vector<UiInput>{{UiKey::Tap, false, 5, 120}}).empty());
    EXPECT_EQ(screen->focusedId(), "inventory");
}

TEST(UiInput, SetFocusedMovesTheOneFocus) {
    auto screen = load();
    screen->setFocused("photo", true);
    screen->setFocused("map", true);
    screen->draw();
    EXPECT_EQ(screen->focusedId(), "map");
    EXPECT_EQ(borderAt(*screen, 250, 56), kBorder);
    screen->setFocused("map", false);
    EXPECT_EQ(screen->focusedId(), "");
    try {
        screen->setFocused("mapview", true);
        FAIL() << "a Panel took the focus";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("is a Panel, which cannot take the focus"),
                  std::string::npos)
            << e.what();
    }
}

TEST(UiInput, FocusTurnsAndActionsAllocateNothing) {
    auto screen = load();
    const std::vector<UiInput> keys{
        {UiKey::Down},      {UiKey::Right}, {UiKey::Right, true}, {UiKey::Select},
        {UiKey::Up},        {UiKey::Left},  {UiKey::Home},        {UiKey::Tap, false, 280, 66},
        {UiKey::Down, true}};
    // Warm up once: the first draw of each state.
    for (const UiInput& k : keys) {
        screen->handleInput({&k, 1});
        screen->draw();
    }
    long events = 0;
    test::startCountingAllocations();
    for (int frame = 0; frame < 50; ++frame) {
        const UiInput& k = keys[static_cast<std::size_t>(frame) % keys.size()];
        events += static_cast<long>(screen->handleInput({&k, 1}).size());
        screen->draw();
    }
    const long allocations = test::stopCountingAllocations();
    EXPECT_EQ(allocations, 0);
    EXPECT_GE(events, 5);  // photo-mode taps and ring picks happened
}

TEST(UiInput, BadActionsAndKeysNameTheLineAndTheReason) {
    struct Case {
        std::string body;  // the layout's content, starting on line 3
        int line;
        std::string reason;
    };
    const std::string button = "<Button x=\"1\" y=\"1\" width=\"9\" height=\"9\" ";
    const std::vector<Case> cases{
        {button + "action=\"dialog:nope\"/>", 3,
         "action \"dialog:nope\": this layout has no <Dialog name=\"nope\">"},
        {button + "action=\"dialog:d\"/>\n<Dialog name=\"d\" x=\"0\" y=\"0\" width=\"9\" "
                  "height=\"9\"><Label x=\"0\" y=\"0\" text=\"{t}\"/></Dialog>",
         3, "the dialog needs a value for {t}, which only the application can give"},
        {button + "action=\"show:ghost\"/>", 3,
         "action targets id \"ghost\", which this layout has"},
        {"\n" + button + "action=\"close\"/>", 4, "only a button in a <Dialog> closes it"},
        {button + "action=\"beam:me\"/>", 3,
         "action \"beam:me\": expected dialog:NAME, close, show:ID"},
        {button + "action=\"say hi!\"/>", 3, "action \"hi!\": an application action's name"},
        {button + "action=\"toggle:\"/>", 3, "nothing after the ':'"},
        {button + "action=\"\"/>", 3, "action=\"\": no action given"},
        {button + "action=\"a b c d e f g h i\"/>", 3, "at most 8 actions per button"},
        {button + "key=\"up\"/>", 3, "key=\"up\": expected select, cancel, confirm, home"},
        {button + "key=\"F1\"/>", 3, "key=\"F1\""},
        {"<Dialog name=\"d\" x=\"0\" y=\"0\" width=\"9\" height=\"9\">\n" + button +
             "action=\"hide:other\"/></Dialog>",
         4, "which neither this dialog nor this layout has"},
    };
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const Case& c = cases[i];
        const auto path = writeUi(
            "bad" + std::to_string(i) + ".xml",
            "<Ui>\n<Layout width=\"64\" height=\"48\">\n" + c.body + "\n</Layout>\n</Ui>\n");
        ScreenOptions options;
        options.width = 64;
        options.height = 48;
        try {
            Screen::load(path, options);
            ADD_FAILURE() << "case " << i << " loaded";
        } catch (const Error& e) {
            const std::string what = e.what();
            const std::string where = path.string() + ":" + std::to_string(c.line) + ": ";
            EXPECT_EQ(what.rfind(where, 0), 0U) << "case " << i << ": " << what;
            EXPECT_NE(what.find(c.reason), std::string::npos) << "case " << i << ": " << what;
        }
    }
    // A layout that is not chosen is checked too.
    const auto other = writeUi("other.xml",
                               "<Ui>\n<Layout width=\"64\" height=\"48\"/>\n<Layout width=\"32\" "
                               "height=\"24\">\n" +
                                   button + "action=\"dialog:x\"/>\n</Layout>\n</Ui>\n");
    ScreenOptions options;
    options.width = 64;
    options.height = 48;
    EXPECT_THROW(Screen::load(other, options), Error);
}

}  // namespace
}  // namespace marq::gfx::ui
