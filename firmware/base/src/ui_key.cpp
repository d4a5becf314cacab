#include "marq/base/ui_key.h"

#include <array>

namespace marq {

std::string_view uiKeyName(UiKey key) {
    static constexpr std::array<std::string_view, std::size(kUiKeys)> kNames = {
        "up",     "down",   "left",   "right",  "select", "cancel", "confirm",
        "home",   "digit0", "digit1", "digit2", "digit3", "digit4", "digit5",
        "digit6", "digit7", "digit8", "digit9", "tap"};
    const auto index = static_cast<std::size_t>(key);
    return index < kNames.size() ? kNames[index] : std::string_view("?");
}

std::optional<UiKey> parseUiKey(std::string_view name) {
    for (const UiKey key : kUiKeys)
        if (uiKeyName(key) == name) return key;
    return std::nullopt;
}

}  // namespace marq
