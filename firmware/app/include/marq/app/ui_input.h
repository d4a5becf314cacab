#pragma once
/// \file
/// Keys and touch to the widget layer (docs/widgets.md, "Input"). The board's
/// key map (hal, board file `input:`) turns evdev events into UI actions;
/// this maps those onto the widget layer's UiKey, so firmware/gfx never
/// sees hal. The frame loop reads a UiInputSource once per frame (a topic:
/// what happened since the last frame) and hands it to the Screen.
///
/// Thread safety: none; the frame loop's thread owns them.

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
class EvdevUiInput final : public UiInputSource {
public:
    /// Throws marq::Error when a named device is missing or cannot be opened.
    /// Taps are scaled from the board's touch screen to the picture's size.
    EvdevUiInput(const hal::BoardFile& board, const std::vector<std::string>& devicePaths,
                 int pictureWidth, int pictureHeight);
    void take(std::vector<gfx::ui::UiInput>& out) override;
    /// "/dev/input/event0 (marq-hil-keys), ..." for the log.
    const std::string& describe() const { return description_; }

private:
    struct Device {
        std::unique_ptr<hal::EvdevDevice> device;
        UiInputMapper mapper;
        bool gone = false;
    };
    std::vector<Device> devices_;
    std::vector<hal::RawInputEvent> raw_;  ///< reserved once
    std::string description_;
};

}  // namespace marq::app
