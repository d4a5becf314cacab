#include "marq/hal/input_config.h"

#include "marq/base/config_table.h"

namespace marq::hal {

const config::Section<InputConfig>& inputSection() {
    using K = config::Keys<InputConfig>;
    static const config::Section<InputConfig> section(
        "input", "Keys and touch drive the UI (docs/widgets.md, \"Input\"); needs `ui`.",
        {K::path("board", &InputConfig::board,
                 "Board file: key map, soft keys, touch screen, device names (docs/boards.md); "
                 "required."),
         K::list(
             "devices", &InputConfig::devices, "strings",
             [](const config::Field& f) {
                 return f.reader.scalar<std::string>(f.node, f.name, "a string");
             },
             "These evdev devices instead of the board's named ones.")},
        {}, [](const YamlReader& r, const YAML::Node& node, InputConfig& input) {
            if (!input.board) r.fail(node, "input needs 'board' (the key map)");
        });
    return section;
}

}  // namespace marq::hal
