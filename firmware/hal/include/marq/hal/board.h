#pragma once
/// \file
/// Board files (bsp/boards/*.yaml): one per board, describing what the
/// firmware needs to know about it — the camera, the display, the GPIO line
/// map, the key map and touch screen, and where its camera calibration lives.
/// The schema is in docs/boards.md. Loading checks it completely and throws
/// marq::Error "FILE:LINE: reason" for the first problem (unknown key,
/// missing field, wrong type, duplicate line or key, bad key name...).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "marq/hal/gpio.h"
#include "marq/hal/input.h"
#include "marq/hal/key_map.h"

namespace marq::hal {

struct BoardCamera {
    std::string source;  ///< "v4l2" or "libcamera"
    std::string device;  ///< v4l2: /dev/videoN; libcamera: camera id (may be empty: first)
    int width = 0;
    int height = 0;
    int fps = 0;
    std::string sensor;  ///< free text: sensor / module, for the docs
};

struct BoardDisplay {
    std::string device;     ///< /dev/dri/cardN
    std::string connector;  ///< e.g. "HDMI-A-1", "DSI-1"; empty: the first connected
    int width = 0;
    int height = 0;
};

struct BoardInput {
    /// evdev devices whose name contains this string (empty: none configured).
    std::string keysDevice;
    std::string touchDevice;
    KeyMap keys;
    TouchConfig touch;
};

struct BoardFile {
    std::filesystem::path file;
    std::string name;
    std::string description;
    std::optional<BoardCamera> camera;
    std::optional<BoardDisplay> display;
    /// Camera calibration (resolved relative to the board file).
    std::filesystem::path calibration;
    std::vector<LineSpec> lines;
    BoardInput input;

    /// The line called `name`; throws marq::Error naming the board's lines.
    const LineSpec& line(const std::string& lineName) const;
};

BoardFile loadBoardFile(const std::filesystem::path& file);

}  // namespace marq::hal
