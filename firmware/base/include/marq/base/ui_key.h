#pragma once
/// \file
/// The UI's key vocabulary, written once: what a key or a touch asks of the
/// UI. The board's key map (hal, board file `input:`) turns evdev codes into
/// these; the widget layer (gfx, UI files' `key="..."`) acts on them; both
/// spell them with the same words, so a board file and a UI file read alike.
/// The handheld convention of thesis chapter 7.5.2 (Signpost 2007): the
/// cursor cross, two soft keys and 0-9 are all a UI may rely on; the left
/// soft key cancels or exits, the right one confirms.
///
/// Thread safety: constants and pure functions.

#include <cstdint>
#include <optional>
#include <string_view>

namespace marq {

enum class UiKey : std::uint8_t {
    Up,       ///< focus the previous button or ring
    Down,     ///< focus the next one
    Left,     ///< turn the ring back one slot (no ring: previous focus)
    Right,    ///< turn the ring on one slot (no ring: next focus)
    Select,   ///< centre of the cursor cross: activate the focused button or ring item
    Cancel,   ///< left soft key: cancels or exits (a button bound to it, else closes the dialog)
    Confirm,  ///< right soft key: confirms a selection (a button bound to it, else as Select)
    Home,     ///< the map (thesis 7.4.1: the home button)
    Digit0,
    Digit1,
    Digit2,
    Digit3,
    Digit4,
    Digit5,
    Digit6,
    Digit7,
    Digit8,
    Digit9,
    Tap,  ///< a touch on the screen outside the soft-key bar (with a position)
};

/// Every key, in declaration order.
inline constexpr UiKey kUiKeys[] = {
    UiKey::Up,     UiKey::Down,    UiKey::Left,   UiKey::Right,  UiKey::Select,
    UiKey::Cancel, UiKey::Confirm, UiKey::Home,   UiKey::Digit0, UiKey::Digit1,
    UiKey::Digit2, UiKey::Digit3,  UiKey::Digit4, UiKey::Digit5, UiKey::Digit6,
    UiKey::Digit7, UiKey::Digit8,  UiKey::Digit9, UiKey::Tap,
};

/// "up", "cancel", "digit7", "tap", ...
std::string_view uiKeyName(UiKey key);
/// The key of a name uiKeyName gives; nullopt for any other text.
std::optional<UiKey> parseUiKey(std::string_view name);

}  // namespace marq
