#pragma once
/// \file
/// Keys and touch to the widget layer (docs/widgets.md, "Input"). The board's
/// key map (hal, board file `input:`) turns evdev events into UI actions;
/// this maps those onto the widget layer's UiKey, so firmware/gfx never
/// sees hal. The frame loop reads a UiInputSource once per frame (a topic:
/// what happened since the last frame) and hands it to the Screen.
///
/// Thread safety: none; the frame loop's thread owns them.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "marq/gfx/ui.h"
#include "marq/hal/board.h"
#include "marq/hal/input.h"

namespace marq::app {

/// A hal action as the widget layer's input (the same key), a tap with its position.
gfx::ui::UiInput uiInputFor(const hal::UiEvent& event);

/// Raw evdev events through one device's key map and tap recogniser into
/// UiInputs. Allocates nothing once the output's capacity is reserved.
class UiInputMapper {
public:
    UiInputMapper(hal::KeyMap keys, hal::TouchConfig touch);
    void setAxes(hal::AxisRange x, hal::AxisRange y) { mapper_.setAxes(x, y); }
    /// Taps come in touch-screen pixels; the UI is laid out on the picture.
    /// With both sizes known, tap positions are scaled to the picture.
    void setPictureSize(int width, int height);
    /// Appends the inputs this event completes (a key press or repeat, a tap
    /// at SYN_REPORT).
    void feed(const hal::RawInputEvent& event, std::vector<gfx::ui::UiInput>& out);

private:
    hal::InputMapper mapper_;
    hal::TouchConfig touch_;
    int pictureWidth_ = 0, pictureHeight_ = 0;
    std::vector<hal::UiEvent> actions_;  ///< reserved once
};

/// The topic the frame loop reads per frame.
class UiInputSource {
public:
    virtual ~UiInputSource() = default;
    /// Appends what arrived since the previous call; never blocks.
    virtual void take(std::vector<gfx::ui::UiInput>& out) = 0;
};

/// The board's evdev devices (input.keys_device / input.touch_device by
/// name, or the given paths), read without blocking each frame.
///
/// A device that is missing at start or unplugged later is looked for again
/// from take(), every kRescanNs, and used as soon as it is back: a kiosk
/// booted without its keypad, or whose keypad was replugged, gets its keys
/// without a restart (and without systemd's restart loop). Only those scans
/// allocate (a directory listing and the opened device), so a frame
/// allocates nothing while every wanted device is open.
class EvdevUiInput final : public UiInputSource {
public:
    /// Two seconds: a replugged keypad works again before a visitor tries a
    /// second key, and the scan (one open and EVIOCGNAME per
    /// /dev/input/event*, about 20 on a Pi) stays off almost every frame.
    static constexpr std::int64_t kRescanNs = 2'000'000'000;

    /// Opens what is there now; a wanted device that is missing is logged
    /// (warning) and waited for. Throws marq::Error when the board names no
    /// device and no path is given, or when a device is there but cannot be
    /// opened (not evdev, or no permission: the unit's DevicePolicy or the
    /// input group), which waiting would not cure.
    /// Taps are scaled from the board's touch screen to the picture's size.
    EvdevUiInput(const hal::BoardFile& board, const std::vector<std::string>& devicePaths,
                 int pictureWidth, int pictureHeight);
    void take(std::vector<gfx::ui::UiInput>& out) override;
    /// "/dev/input/event0 (marq-hil-keys), waiting for 'marq-hil-touch'" for
    /// the log: the open devices and the wanted ones not (yet) found.
    std::string describe() const;

private:
    /// One device the configuration asks for: a name (substring of the
    /// evdev name, from the board file) or a path.
    struct Wanted {
        std::string name;
        std::string path;
        bool found = false;
    };
    struct Device {
        std::unique_ptr<hal::EvdevDevice> device;
        UiInputMapper mapper;
        std::size_t wanted;  ///< index into wanted_
    };
    /// Opens the missing wanted devices that are there now; `atStart`
    /// rethrows what cannot be opened, later it is logged.
    void attachMissing(bool atStart);
    void attach(const std::string& path, std::size_t wanted, bool atStart);
    void dropGone();

    hal::KeyMap keys_;
    hal::TouchConfig touch_;
    int pictureWidth_, pictureHeight_;
    std::string boardName_;
    std::vector<Wanted> wanted_;
    std::vector<Device> devices_;
    std::size_t missing_ = 0;
    std::int64_t nextScanNs_ = 0;
    std::vector<hal::RawInputEvent> raw_;  ///< reserved once
};

}  // namespace marq::app
