#pragma once
/// \file
/// The pipeline configuration's `input:` section: the board's keys and
/// touch screen driving the widget layer (docs/widgets.md, "Input"). Read
/// from its table (inputSection(), the keys and docs of docs/config.md
/// "input"); the board file it names is loaded by loadBoardFile (board.h).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace marq::config {
template <typename S>
class Section;
}  // namespace marq::config

namespace marq::hal {

struct InputConfig {
    /// Board file with the key map, soft keys, touch screen and the input
    /// devices' names (docs/boards.md); none: no input.
    std::optional<std::filesystem::path> board;
    /// evdev devices read instead of the board's named ones.
    std::vector<std::string> devices;
};

/// The table of the `input:` section; a present section needs `board`.
/// Built on first use; immutable after.
const config::Section<InputConfig>& inputSection();

}  // namespace marq::hal
