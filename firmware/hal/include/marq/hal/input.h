#pragma once
/// \file
/// Keys and touch from evdev devices, turned into UI actions. Keys go
/// through the board's KeyMap (key_map.h); touch screens speak multitouch
/// protocol B (Documentation/input/multi-touch-protocol.rst: ABS_MT_SLOT
/// selects a contact slot, ABS_MT_TRACKING_ID >= 0 starts a contact in it
/// and -1 ends it, SYN_REPORT closes a frame). A short touch that lifts
/// where it started is a tap; on the soft-key bar at the bottom of the
/// screen (thesis 7.5.2: the on-screen areas next to the two soft keys) a
/// tap on the left half cancels and on the right half confirms, elsewhere
/// it is a Tap at the screen position.
///
/// InputMapper is pure (events in, actions out) so recorded sequences test
/// it; EvdevDevice reads a real /dev/input/eventN.
///
/// Thread safety: none.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "marq/base/unique_fd.h"
#include "marq/hal/key_map.h"

namespace marq::hal {

/// One evdev event (struct input_event without the kernel's timeval layout).
struct RawInputEvent {
    std::int64_t timestampNs = 0;
    std::uint16_t type = 0;
    std::uint16_t code = 0;
    std::int32_t value = 0;
};

struct UiEvent {
    UiAction action = UiAction::Select;
    std::int64_t timestampNs = 0;
    /// Keys: the key code; touch: the slot of the contact.
    std::uint16_t code = 0;
    /// Keys: an autorepeat of a held key.
    bool repeat = false;
    bool fromTouch = false;
    /// Touch: where the contact lifted, in screen pixels.
    int x = 0;
    int y = 0;
};

struct TouchConfig {
    int screenWidth = 0;  ///< 0: no touch screen
    int screenHeight = 0;
    /// The soft-key bar's height as a fraction of the screen (0: none).
    double softKeyBar = 0.12;
    /// A tap moves at most this far (screen pixels) and lasts at most this long.
    int tapMaxMovePx = 24;
    std::int64_t tapMaxNs = 600'000'000;
};

/// The range the device reports for one axis (EVIOCGABS min/max).
struct AxisRange {
    int min = 0;
    int max = 0;
};

class InputMapper {
public:
    InputMapper(KeyMap keys, TouchConfig touch);
    /// The device's ABS_MT_POSITION_X/Y ranges (screen coordinates by default).
    void setAxes(AxisRange x, AxisRange y);
    /// Feeds one event; completed actions are appended to `out`.
    void feed(const RawInputEvent& event, std::vector<UiEvent>& out);

    /// Contacts currently down (for tests and status).
    int activeContacts() const;
    std::uint64_t droppedFrames() const { return dropped_; }

    static constexpr int kSlots = 10;

private:
    struct Slot {
        int trackingId = -1;  // committed state
        int x = 0, y = 0;
        int startX = 0, startY = 0;
        std::int64_t startNs = 0;
        int maxMove = 0;
        // Changes within the current frame, applied at SYN_REPORT.
        bool idChanged = false;
        int newId = -1;
    };
    void commit(std::int64_t timestampNs, std::vector<UiEvent>& out);
    void lifted(int slot, const Slot& s, std::int64_t timestampNs, std::vector<UiEvent>& out) const;
    int toScreenX(int raw) const;
    int toScreenY(int raw) const;

    KeyMap keys_;
    TouchConfig touch_;
    AxisRange xAxis_, yAxis_;
    std::array<Slot, kSlots> slots_{};
    std::array<int, kSlots> pendingX_{}, pendingY_{};
    int currentSlot_ = 0;
    bool dropping_ = false;
    std::uint64_t dropped_ = 0;
};

/// An evdev input device, opened read-only and non-blocking.
class EvdevDevice {
public:
    explicit EvdevDevice(const std::string& path);
    const std::string& path() const { return path_; }
    const std::string& name() const { return name_; }
    bool hasMultitouch() const { return multitouch_; }
    AxisRange xAxis() const { return x_; }
    AxisRange yAxis() const { return y_; }
    int fd() const { return fd_.get(); }
    /// Appends the queued events without blocking; false when the device is gone (ENODEV).
    bool read(std::vector<RawInputEvent>& out);

private:
    std::string path_, name_;
    UniqueFd fd_;
    bool multitouch_ = false;
    AxisRange x_, y_;
};

/// /dev/input/event* whose device name contains `nameContains` (all if empty).
std::vector<std::string> findInputDevices(const std::string& nameContains);

}  // namespace marq::hal
