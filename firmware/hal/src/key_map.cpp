#include "marq/hal/key_map.h"

#include <linux/input-event-codes.h>

#include <array>
#include <charconv>
#include <utility>

#include "marq/base/error.h"

namespace marq::hal {
namespace {

// The keys handhelds and kiosks use (linux/input-event-codes.h); others by number.
#define MARQ_KEY(k) \
    { #k, k }
constexpr std::pair<std::string_view, std::uint16_t> kKeys[] = {
    MARQ_KEY(KEY_ESC),        MARQ_KEY(KEY_1),         MARQ_KEY(KEY_2),
    MARQ_KEY(KEY_3),          MARQ_KEY(KEY_4),         MARQ_KEY(KEY_5),
    MARQ_KEY(KEY_6),          MARQ_KEY(KEY_7),         MARQ_KEY(KEY_8),
    MARQ_KEY(KEY_9),          MARQ_KEY(KEY_0),         MARQ_KEY(KEY_BACKSPACE),
    MARQ_KEY(KEY_TAB),        MARQ_KEY(KEY_ENTER),     MARQ_KEY(KEY_SPACE),
    MARQ_KEY(KEY_F1),         MARQ_KEY(KEY_F2),        MARQ_KEY(KEY_F3),
    MARQ_KEY(KEY_F4),         MARQ_KEY(KEY_F5),        MARQ_KEY(KEY_F6),
    MARQ_KEY(KEY_F7),         MARQ_KEY(KEY_F8),        MARQ_KEY(KEY_F9),
    MARQ_KEY(KEY_F10),        MARQ_KEY(KEY_F11),       MARQ_KEY(KEY_F12),
    MARQ_KEY(KEY_KP0),        MARQ_KEY(KEY_KP1),       MARQ_KEY(KEY_KP2),
    MARQ_KEY(KEY_KP3),        MARQ_KEY(KEY_KP4),       MARQ_KEY(KEY_KP5),
    MARQ_KEY(KEY_KP6),        MARQ_KEY(KEY_KP7),       MARQ_KEY(KEY_KP8),
    MARQ_KEY(KEY_KP9),        MARQ_KEY(KEY_KPENTER),   MARQ_KEY(KEY_HOME),
    MARQ_KEY(KEY_UP),         MARQ_KEY(KEY_LEFT),      MARQ_KEY(KEY_RIGHT),
    MARQ_KEY(KEY_DOWN),       MARQ_KEY(KEY_END),       MARQ_KEY(KEY_POWER),
    MARQ_KEY(KEY_MENU),       MARQ_KEY(KEY_BACK),      MARQ_KEY(KEY_HOMEPAGE),
    MARQ_KEY(KEY_CAMERA),     MARQ_KEY(KEY_VOLUMEUP),  MARQ_KEY(KEY_VOLUMEDOWN),
    MARQ_KEY(KEY_OK),         MARQ_KEY(KEY_SELECT),    MARQ_KEY(KEY_CANCEL),
    MARQ_KEY(KEY_PROG1),      MARQ_KEY(KEY_PROG2),     MARQ_KEY(KEY_PROG3),
    MARQ_KEY(KEY_PROG4),      MARQ_KEY(BTN_0),         MARQ_KEY(BTN_1),
    MARQ_KEY(BTN_2),          MARQ_KEY(BTN_3),         MARQ_KEY(BTN_4),
    MARQ_KEY(BTN_5),          MARQ_KEY(BTN_6),         MARQ_KEY(BTN_7),
    MARQ_KEY(BTN_8),          MARQ_KEY(BTN_9),         MARQ_KEY(BTN_LEFT),
    MARQ_KEY(BTN_RIGHT),      MARQ_KEY(BTN_TOUCH),     MARQ_KEY(BTN_SELECT),
    MARQ_KEY(BTN_DPAD_UP),    MARQ_KEY(BTN_DPAD_DOWN), MARQ_KEY(BTN_DPAD_LEFT),
    MARQ_KEY(BTN_DPAD_RIGHT),
};
#undef MARQ_KEY

}  // namespace

std::optional<std::uint16_t> keyCodeByName(std::string_view name) {
    for (const auto& [n, code] : kKeys)
        if (n == name) return code;
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(name.data(), name.data() + name.size(), value);
    if (!name.empty() && ec == std::errc() && end == name.data() + name.size() && value <= KEY_MAX)
        return static_cast<std::uint16_t>(value);
    return std::nullopt;
}

std::string keyName(std::uint16_t code) {
    for (const auto& [n, c] : kKeys)
        if (c == code) return std::string(n);
    return "code " + std::to_string(code);
}

void KeyMap::setSoftKeys(std::uint16_t left, std::uint16_t right) {
    if (left == right) throw Error("the left and right soft keys are both " + keyName(left));
    map(left, UiAction::Cancel);
    map(right, UiAction::Confirm);
}

void KeyMap::map(std::uint16_t code, UiAction action) {
    if (action == UiAction::Tap) throw Error("'tap' comes from the touch screen, not from a key");
    const auto [it, inserted] = entries_.emplace(code, action);
    if (!inserted)
        throw Error(keyName(code) + " is mapped twice (" + std::string(uiKeyName(it->second)) +
                    " and " + std::string(uiKeyName(action)) + ")");
}

std::optional<UiAction> KeyMap::action(std::uint16_t code) const {
    const auto it = entries_.find(code);
    if (it == entries_.end()) return std::nullopt;
    return it->second;
}

KeyMap KeyMap::handheldDefault() {
    KeyMap m;
    m.setSoftKeys(KEY_F1, KEY_F2);
    m.map(KEY_UP, UiAction::Up);
    m.map(KEY_DOWN, UiAction::Down);
    m.map(KEY_LEFT, UiAction::Left);
    m.map(KEY_RIGHT, UiAction::Right);
    m.map(KEY_ENTER, UiAction::Select);
    m.map(KEY_HOME, UiAction::Home);
    constexpr std::uint16_t digits[] = {KEY_0, KEY_1, KEY_2, KEY_3, KEY_4,
                                        KEY_5, KEY_6, KEY_7, KEY_8, KEY_9};
    for (int d = 0; d < 10; ++d)
        m.map(digits[d], static_cast<UiAction>(static_cast<int>(UiAction::Digit0) + d));
    return m;
}

}  // namespace marq::hal
