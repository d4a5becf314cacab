// Key map and the multitouch protocol B state machine on recorded event
// sequences (as evtest prints them).
#include <gtest/gtest.h>
#include <linux/input-event-codes.h>

#include <vector>

#include "marq/base/error.h"
#include "marq/hal/input.h"
#include "marq/hal/key_map.h"

using namespace marq::hal;

namespace {

constexpr std::int64_t kMs = 1'000'000;

struct Recorder {
    InputMapper mapper;
    std::vector<UiEvent> out;
    std::int64_t t = 0;
    void ev(std::uint16_t type, std::uint16_t code, std::int32_t value) {
        mapper.feed({t, type, code, value}, out);
    }
    void syn() { ev(EV_SYN, SYN_REPORT, 0); }
    void key(std::uint16_t code, std::int32_t value) {
        ev(EV_KEY, code, value);
        syn();
    }
    void down(int slot, int id, int x, int y) {
        ev(EV_ABS, ABS_MT_SLOT, slot);
        ev(EV_ABS, ABS_MT_TRACKING_ID, id);
        ev(EV_ABS, ABS_MT_POSITION_X, x);
        ev(EV_ABS, ABS_MT_POSITION_Y, y);
    }
    void up(int slot) {
        ev(EV_ABS, ABS_MT_SLOT, slot);
        ev(EV_ABS, ABS_MT_TRACKING_ID, -1);
    }
};

TouchConfig screen() {
    TouchConfig t;
    t.screenWidth = 800;
    t.screenHeight = 480;
    t.softKeyBar = 0.125;  // bottom 60 px
    return t;
}

}  // namespace

TEST(KeyMap, SoftKeysFollowTheThesisConvention) {
    KeyMap m;
    m.setSoftKeys(KEY_F1, KEY_F2);
    EXPECT_EQ(m.action(KEY_F1), UiAction::Cancel);
    EXPECT_EQ(m.action(KEY_F2), UiAction::Confirm);
    EXPECT_FALSE(m.action(KEY_F3));
}

TEST(KeyMap, HandheldDefaultHasCursorCrossSoftKeysAndDigits) {
    const KeyMap m = KeyMap::handheldDefault();
    EXPECT_EQ(m.action(KEY_UP), UiAction::Up);
    EXPECT_EQ(m.action(KEY_LEFT), UiAction::Left);
    EXPECT_EQ(m.action(KEY_ENTER), UiAction::Select);
    EXPECT_EQ(m.action(KEY_F1), UiAction::Cancel);
    EXPECT_EQ(m.action(KEY_F2), UiAction::Confirm);
    EXPECT_EQ(m.action(KEY_0), UiAction::Digit0);
    EXPECT_EQ(m.action(KEY_9), UiAction::Digit9);
    EXPECT_EQ(m.entries().size(), 18u);
}

TEST(KeyMap, RejectsDoubleMappingsAndKeyTaps) {
    KeyMap m;
    m.setSoftKeys(KEY_F1, KEY_F2);
    EXPECT_THROW(m.map(KEY_F1, UiAction::Up), marq::Error);
    EXPECT_THROW(m.map(KEY_A, UiAction::Tap), marq::Error);
    KeyMap same;
    EXPECT_THROW(same.setSoftKeys(KEY_F1, KEY_F1), marq::Error);
}

TEST(KeyMap, KeyNamesRoundTrip) {
    EXPECT_EQ(keyCodeByName("KEY_F1"), KEY_F1);
    EXPECT_EQ(keyCodeByName("BTN_0"), BTN_0);
    EXPECT_EQ(keyCodeByName("30"), 30);
    EXPECT_FALSE(keyCodeByName("KEY_NOPE"));
    EXPECT_FALSE(keyCodeByName("99999"));
    EXPECT_EQ(keyName(KEY_ENTER), "KEY_ENTER");
    EXPECT_EQ(keyName(KEY_A), "code 30");
    EXPECT_EQ(marq::parseUiKey("digit7"), UiAction::Digit7);
    EXPECT_EQ(uiKeyName(UiAction::Digit7), "digit7");
    EXPECT_FALSE(marq::parseUiKey("fire"));
}

TEST(InputMapper, KeyPressesRepeatsAndReleases) {
    Recorder r{InputMapper(KeyMap::handheldDefault(), {}), {}};
    r.key(KEY_F2, 1);
    r.key(KEY_F2, 0);
    r.key(KEY_DOWN, 1);
    r.key(KEY_DOWN, 2);
    r.key(KEY_DOWN, 0);
    r.key(KEY_A, 1);  // not in the map
    ASSERT_EQ(r.out.size(), 3u);
    EXPECT_EQ(r.out[0].action, UiAction::Confirm);
    EXPECT_EQ(r.out[1].action, UiAction::Down);
    EXPECT_FALSE(r.out[1].repeat);
    EXPECT_TRUE(r.out[2].repeat);
}

TEST(InputMapper, TapInTheMiddleIsATapAtItsPosition) {
    Recorder r{InputMapper(KeyMap{}, screen()), {}};
    r.t = 0;
    r.down(0, 17, 400, 200);
    r.syn();
    EXPECT_EQ(r.mapper.activeContacts(), 1);
    r.t = 80 * kMs;
    r.ev(EV_ABS, ABS_MT_POSITION_X, 403);  // a finger wobbles a little
    r.syn();
    r.t = 120 * kMs;
    r.up(0);
    r.syn();
    EXPECT_EQ(r.mapper.activeContacts(), 0);
    ASSERT_EQ(r.out.size(), 1u);
    EXPECT_EQ(r.out[0].action, UiAction::Tap);
    EXPECT_TRUE(r.out[0].fromTouch);
    EXPECT_EQ(r.out[0].x, 403);
    EXPECT_EQ(r.out[0].y, 200);
}

TEST(InputMapper, SoftKeyBarLeftCancelsRightConfirms) {
    Recorder r{InputMapper(KeyMap{}, screen()), {}};
    r.down(0, 1, 50, 460);
    r.syn();
    r.up(0);
    r.syn();
    r.down(0, 2, 750, 470);
    r.syn();
    r.up(0);
    r.syn();
    r.down(0, 3, 750, 400);  // above the bar
    r.syn();
    r.up(0);
    r.syn();
    ASSERT_EQ(r.out.size(), 3u);
    EXPECT_EQ(r.out[0].action, UiAction::Cancel);
    EXPECT_EQ(r.out[1].action, UiAction::Confirm);
    EXPECT_EQ(r.out[2].action, UiAction::Tap);
}

TEST(InputMapper, SwipesAndLongPressesAreNotTaps) {
    Recorder r{InputMapper(KeyMap{}, screen()), {}};
    r.down(0, 1, 100, 100);
    r.syn();
    r.ev(EV_ABS, ABS_MT_POSITION_X, 300);
    r.syn();
    r.ev(EV_ABS, ABS_MT_POSITION_X, 102);  // back near the start: still a swipe
    r.syn();
    r.up(0);
    r.syn();
    r.down(0, 2, 100, 100);
    r.syn();
    r.t = 2000 * kMs;
    r.up(0);
    r.syn();
    EXPECT_TRUE(r.out.empty());
}

TEST(InputMapper, TwoFingersInTwoSlots) {
    // Recorded protocol B: finger A in slot 0, finger B joins in slot 1,
    // A lifts (B stays), B lifts. Only the changed slot is reported.
    Recorder r{InputMapper(KeyMap{}, screen()), {}};
    r.down(0, 45, 100, 100);
    r.syn();
    r.down(1, 46, 600, 300);
    r.syn();
    EXPECT_EQ(r.mapper.activeContacts(), 2);
    r.up(0);
    r.syn();
    EXPECT_EQ(r.mapper.activeContacts(), 1);
    ASSERT_EQ(r.out.size(), 1u);
    EXPECT_EQ(r.out[0].code, 0);
    EXPECT_EQ(r.out[0].x, 100);
    r.ev(EV_ABS, ABS_MT_SLOT, 1);
    r.ev(EV_ABS, ABS_MT_TRACKING_ID, -1);
    r.syn();
    ASSERT_EQ(r.out.size(), 2u);
    EXPECT_EQ(r.out[1].code, 1);
    EXPECT_EQ(r.out[1].x, 600);
    EXPECT_EQ(r.out[1].y, 300);
}

TEST(InputMapper, PositionsAreScaledFromTheDeviceRange) {
    Recorder r{InputMapper(KeyMap{}, screen()), {}};
    r.mapper.setAxes({0, 4095}, {0, 4095});
    r.down(0, 1, 4095, 0);
    r.syn();
    r.up(0);
    r.syn();
    ASSERT_EQ(r.out.size(), 1u);
    EXPECT_EQ(r.out[0].x, 799);
    EXPECT_EQ(r.out[0].y, 0);
}

TEST(InputMapper, SynDroppedForgetsContactsUntilTheNextReport) {
    Recorder r{InputMapper(KeyMap::handheldDefault(), screen()), {}};
    r.down(0, 1, 100, 100);
    r.syn();
    r.ev(EV_SYN, SYN_DROPPED, 0);
    r.ev(EV_KEY, KEY_F1, 1);  // inside the lost frame: dropped
    r.up(0);
    r.syn();
    EXPECT_TRUE(r.out.empty());
    EXPECT_EQ(r.mapper.activeContacts(), 0);
    EXPECT_EQ(r.mapper.droppedFrames(), 1u);
    r.key(KEY_F1, 1);
    ASSERT_EQ(r.out.size(), 1u);
    EXPECT_EQ(r.out[0].action, UiAction::Cancel);
}
