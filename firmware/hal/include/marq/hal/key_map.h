#pragma once
/// \file
/// Keys to UI actions. A board's key map (board file, `keys:`) says which
/// evdev key does what. The handheld convention of thesis chapter 7.5.2
/// (Signpost 2007) is built in: the soft keys are always mapped so that the
/// left one cancels or exits and the right one confirms.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "marq/base/ui_key.h"

namespace marq::hal {

/// A key map's actions are the UI's keys (marq/base/ui_key.h: the names a
/// board file's `keys:` uses, and what the widget layer acts on).
using UiAction = UiKey;

/// The evdev code of a key name ("KEY_F1", "BTN_0", or a number); nullopt if unknown.
std::optional<std::uint16_t> keyCodeByName(std::string_view name);
/// "KEY_F1", or "code N" for codes without a name here.
std::string keyName(std::uint16_t code);

class KeyMap {
public:
    /// The two soft keys; they map to Cancel (left) and Confirm (right).
    void setSoftKeys(std::uint16_t left, std::uint16_t right);
    /// Throws marq::Error if `code` is already mapped (soft keys included),
    /// or if `action` is Tap (only touches tap).
    void map(std::uint16_t code, UiAction action);
    std::optional<UiAction> action(std::uint16_t code) const;
    const std::map<std::uint16_t, UiAction>& entries() const { return entries_; }
    bool empty() const { return entries_.empty(); }

    /// The thesis' handheld layout on a standard keyboard: arrows, Enter
    /// selects, F1/F2 soft keys (left cancels, right confirms), Home, 0-9.
    static KeyMap handheldDefault();

private:
    std::map<std::uint16_t, UiAction> entries_;
};

}  // namespace marq::hal
