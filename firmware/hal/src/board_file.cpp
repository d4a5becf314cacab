#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <ios>
#include <set>
#include <string>

#include "marq/base/error.h"
#include "marq/base/yaml_reader.h"
#include "marq/hal/board.h"

namespace marq::hal {
namespace {

using Reader = YamlReader;

BoardCamera readCamera(const Reader& r, const YAML::Node& n) {
    r.onlyKeys(n, "camera", {"source", "device", "width", "height", "fps", "sensor"});
    BoardCamera c;
    c.source = r.scalar<std::string>(r.required(n, "source", "camera"), "camera.source",
                                     "'v4l2' or 'libcamera'");
    if (c.source != "v4l2" && c.source != "libcamera")
        r.fail(n["source"], "camera.source must be 'v4l2' or 'libcamera', got '" + c.source + "'");
    if (n["device"]) c.device = r.scalar<std::string>(n["device"], "camera.device", "a string");
    if (c.source == "v4l2" && c.device.empty())
        r.fail(n, "camera.source v4l2 needs camera.device (e.g. /dev/video0)");
    c.width = r.positive(r.required(n, "width", "camera"), "camera.width");
    c.height = r.positive(r.required(n, "height", "camera"), "camera.height");
    if (n["fps"]) c.fps = r.positive(n["fps"], "camera.fps");
    if (n["sensor"]) c.sensor = r.scalar<std::string>(n["sensor"], "camera.sensor", "a string");
    return c;
}

BoardDisplay readDisplay(const Reader& r, const YAML::Node& n) {
    r.onlyKeys(n, "display", {"device", "connector", "width", "height"});
    BoardDisplay d;
    d.device = r.scalar<std::string>(r.required(n, "device", "display"), "display.device",
                                     "a DRM device path");
    if (n["connector"])
        d.connector = r.scalar<std::string>(n["connector"], "display.connector", "a string");
    d.width = r.positive(r.required(n, "width", "display"), "display.width");
    d.height = r.positive(r.required(n, "height", "display"), "display.height");
    return d;
}

LineSpec readLine(const Reader& r, const std::string& name, const YAML::Node& n,
                  const std::string& defaultChip) {
    const std::string where = "gpio line '" + name + "'";
    r.onlyKeys(n, where,
               {"chip", "offset", "line", "direction", "active_low", "bias", "debounce_ms", "safe",
                "pin", "description"});
    LineSpec s;
    s.name = name;
    s.chip = n["chip"] ? r.scalar<std::string>(n["chip"], "chip", "a chip name, path or label")
                       : defaultChip;
    if (n["offset"] && n["line"]) r.fail(n["line"], where + ": give 'offset' or 'line', not both");
    if (n["offset"]) {
        const int offset = r.scalar<int>(n["offset"], "offset", "a line offset (0, 1, ...)");
        if (offset < 0) r.fail(n["offset"], where + ": offset must not be negative");
        s.offset = static_cast<unsigned>(offset);
        if (s.chip.empty())
            r.fail(n["offset"], where + ": an offset needs a chip ('chip' here or gpio.chip)");
    } else if (n["line"]) {
        s.lineName = r.scalar<std::string>(n["line"], "line", "the kernel's line name");
    } else {
        r.fail(n, where + " needs 'offset' (with a chip) or 'line' (the kernel's line name)");
    }
    const auto direction = r.scalar<std::string>(r.required(n, "direction", where), "direction",
                                                 "'input' or 'output'");
    if (direction == "input")
        s.direction = LineDirection::Input;
    else if (direction == "output")
        s.direction = LineDirection::Output;
    else
        r.fail(n["direction"],
               where + ": direction must be 'input' or 'output', got '" + direction + "'");
    if (n["active_low"])
        s.activeLow = r.scalar<bool>(n["active_low"], "active_low", "true or false");
    if (n["bias"]) {
        const auto bias = r.scalar<std::string>(n["bias"], "bias", "a bias");
        if (!parseLineBias(bias, s.bias))
            r.fail(
                n["bias"],
                where + ": bias must be as-is, disabled, pull-up or pull-down, got '" + bias + "'");
    }
    const bool output = s.direction == LineDirection::Output;
    if (n["debounce_ms"]) {
        if (output) r.fail(n["debounce_ms"], where + ": debounce_ms is for inputs");
        const double ms = r.scalar<double>(n["debounce_ms"], "debounce_ms", "milliseconds");
        if (ms < 0 || ms > 1000) r.fail(n["debounce_ms"], where + ": debounce_ms must be 0..1000");
        s.debounceNs = static_cast<std::int64_t>(ms * 1e6);
    }
    if (n["safe"]) {
        if (!output) r.fail(n["safe"], where + ": 'safe' is for outputs");
        const auto safe = r.scalar<std::string>(n["safe"], "safe", "'active' or 'inactive'");
        if (safe == "active")
            s.safeValue = true;
        else if (safe == "inactive")
            s.safeValue = false;
        else
            r.fail(n["safe"], where + ": safe must be 'active' or 'inactive', got '" + safe + "'");
    } else if (output) {
        // No default: what is safe for a relay or a lamp is a decision, not a guess.
        r.fail(n, where + ": an output needs 'safe: active' or 'safe: inactive'");
    }
    if (n["pin"]) s.description = r.scalar<std::string>(n["pin"], "pin", "text");
    if (n["description"]) {
        const auto text = r.scalar<std::string>(n["description"], "description", "text");
        s.description = s.description.empty() ? text : s.description + "; " + text;
    }
    return s;
}

std::uint16_t keyCode(const Reader& r, const YAML::Node& node, const std::string& where) {
    const auto name = r.scalar<std::string>(node, where, "a key name such as KEY_F1");
    const auto code = keyCodeByName(name);
    if (!code) r.fail(node, where + ": unknown key '" + name + "' (KEY_*, BTN_* or a key code)");
    return *code;
}

void readInput(const Reader& r, const YAML::Node& n, BoardInput& in) {
    r.onlyKeys(n, "input", {"keys_device", "touch_device", "soft_keys", "keys", "touch"});
    if (n["keys_device"])
        in.keysDevice = r.scalar<std::string>(n["keys_device"], "keys_device", "a device name");
    if (n["touch_device"])
        in.touchDevice = r.scalar<std::string>(n["touch_device"], "touch_device", "a device name");
    if (const YAML::Node soft = n["soft_keys"]) {
        r.onlyKeys(soft, "input.soft_keys", {"left", "right"});
        const auto left = keyCode(r, r.required(soft, "left", "input.soft_keys"), "soft_keys.left");
        const auto right =
            keyCode(r, r.required(soft, "right", "input.soft_keys"), "soft_keys.right");
        try {
            in.keys.setSoftKeys(left, right);
        } catch (const Error& e) {
            r.fail(soft, e.what());
        }
    }
    if (const YAML::Node keys = n["keys"]) {
        if (!keys.IsMap()) r.fail(keys, "input.keys must map key names to actions");
        std::set<std::string> seen;
        for (const auto& entry : keys) {
            const auto keyNameText = r.key(entry.first, "input.keys");
            if (!seen.insert(keyNameText).second)
                r.fail(entry.first, "input.keys: " + keyNameText + " appears twice");
            const auto code = keyCode(r, entry.first, "input.keys");
            const auto actionName = r.scalar<std::string>(entry.second, keyNameText, "an action");
            const std::optional<UiAction> parsed = parseUiKey(actionName);
            if (!parsed)
                r.fail(entry.second, "input.keys: unknown action '" + actionName +
                                         "' (up, down, left, right, select, cancel, confirm, "
                                         "home, digit0..digit9)");
            const UiAction action = *parsed;
            if (action == UiAction::Cancel || action == UiAction::Confirm) {
                if (n["soft_keys"])
                    r.fail(entry.second,
                           "input.keys: " + actionName +
                               " belongs to the soft keys (left cancels, right confirms); map "
                               "the key under input.soft_keys");
            }
            try {
                in.keys.map(code, action);
            } catch (const Error& e) {
                r.fail(entry.first, std::string("input.keys: ") + e.what());
            }
        }
    }
    if (const YAML::Node t = n["touch"]) {
        r.onlyKeys(t, "input.touch",
                   {"width", "height", "soft_key_bar", "tap_max_move_px", "tap_max_ms"});
        in.touch.screenWidth = r.positive(r.required(t, "width", "input.touch"), "touch.width");
        in.touch.screenHeight = r.positive(r.required(t, "height", "input.touch"), "touch.height");
        if (t["soft_key_bar"]) {
            in.touch.softKeyBar =
                r.scalar<double>(t["soft_key_bar"], "soft_key_bar", "a fraction of the height");
            if (in.touch.softKeyBar < 0 || in.touch.softKeyBar > 0.5)
                r.fail(t["soft_key_bar"], "input.touch.soft_key_bar must be 0..0.5");
        }
        if (t["tap_max_move_px"])
            in.touch.tapMaxMovePx = r.positive(t["tap_max_move_px"], "tap_max_move_px");
        if (t["tap_max_ms"])
            in.touch.tapMaxNs =
                static_cast<std::int64_t>(r.positive(t["tap_max_ms"], "tap_max_ms")) * 1'000'000;
    }
    if (!in.touchDevice.empty() && in.touch.screenWidth == 0)
        r.fail(n, "input.touch_device needs input.touch (width, height)");
}

}  // namespace

const LineSpec& BoardFile::line(const std::string& lineName) const {
    for (const auto& l : lines)
        if (l.name == lineName) return l;
    std::string known;
    for (const auto& l : lines) known += (known.empty() ? "" : ", ") + l.name;
    throw Error::inFile(
        file, "no GPIO line '" + lineName + "' (lines: " + (known.empty() ? "none" : known) + ")");
}

BoardFile loadBoardFile(const std::filesystem::path& file) {
    YAML::Node root;
    // A directory opens but fails on the first read (std::ios_base::failure
    // from yaml-cpp's stream, not a YAML::Exception). The error_code form:
    // a name the kernel refuses (ENAMETOOLONG) is a bad board path, not a
    // std::filesystem_error escaping to the caller (found by fuzz_exhibit_yaml).
    std::error_code statError;
    if (std::filesystem::is_directory(file, statError))
        throw Error::inFile(file, "is a directory, not a board file");
    try {
        root = YAML::LoadFile(file.string());
    } catch (const YAML::BadFile&) {
        throw Error::inFile(file, "cannot open board file");
    } catch (const std::ios_base::failure& e) {
        throw Error::inFile(file, std::string("cannot read board file: ") + e.what());
    } catch (const YAML::ParserException& e) {
        throw Error::atLine(file, e.mark.line + 1, "YAML syntax error: " + e.msg);
    }
    const Reader r(file);
    if (!root.IsMap()) throw Error::inFile(file, "a board file is a mapping with at least 'board'");
    r.onlyKeys(root, "the board file",
               {"board", "description", "camera", "display", "calibration", "gpio", "input"});
    BoardFile board;
    board.file = file;
    board.name = r.scalar<std::string>(r.required(root, "board", "the board file"), "board",
                                       "the board's name");
    if (root["description"])
        board.description = r.scalar<std::string>(root["description"], "description", "text");
    if (root["camera"]) board.camera = readCamera(r, root["camera"]);
    if (root["display"]) board.display = readDisplay(r, root["display"]);
    if (root["calibration"]) board.calibration = r.path(root["calibration"], "calibration");
    if (const YAML::Node gpio = root["gpio"]) {
        r.onlyKeys(gpio, "gpio", {"chip", "lines"});
        const std::string chip =
            gpio["chip"] ? r.scalar<std::string>(gpio["chip"], "gpio.chip", "a chip") : "";
        if (const YAML::Node lines = gpio["lines"]) {
            if (!lines.IsMap()) r.fail(lines, "gpio.lines must map line names to line settings");
            std::set<std::string> seen;
            for (const auto& entry : lines) {
                const auto name = r.key(entry.first, "gpio.lines");
                if (!seen.insert(name).second)
                    r.fail(entry.first, "gpio line '" + name + "' appears twice");
                LineSpec spec = readLine(r, name, entry.second, chip);
                for (const auto& other : board.lines) {
                    const bool sameOffset = spec.offset && other.offset &&
                                            *spec.offset == *other.offset &&
                                            spec.chip == other.chip;
                    const bool sameName = !spec.lineName.empty() &&
                                          spec.lineName == other.lineName &&
                                          spec.chip == other.chip;
                    if (sameOffset || sameName)
                        r.fail(entry.first, "gpio lines '" + other.name + "' and '" + name +
                                                "' are the same line");
                }
                board.lines.push_back(std::move(spec));
            }
        }
    }
    if (root["input"]) readInput(r, root["input"], board.input);
    return board;
}

}  // namespace marq::hal
