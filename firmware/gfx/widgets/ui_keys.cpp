// The names UI files bind buttons to keys with (`key="home"`); the same
// words as hal's key map, so a board file and a UI file read alike.
#include <array>

#include "marq/gfx/ui.h"

namespace marq::gfx::ui {

std::string_view uiKeyName(UiKey key) {
    static constexpr std::array<std::string_view, 19> kNames = {
        "up",     "down",   "left",   "right",  "select", "cancel", "confirm",
        "home",   "digit0", "digit1", "digit2", "digit3", "digit4", "digit5",
        "digit6", "digit7", "digit8", "digit9", "tap"};
    const auto index = static_cast<std::size_t>(key);
    return index < kNames.size() ? kNames[index] : std::string_view("?");
}

}  // namespace marq::gfx::ui
