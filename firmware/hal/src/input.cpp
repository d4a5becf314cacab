#include "marq/hal/input.h"

#include <fcntl.h>
#include <linux/input.h>
#include <sys/ioctl.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <filesystem>

#include "marq/base/error.h"

namespace marq::hal {

InputMapper::InputMapper(KeyMap keys, TouchConfig touch)
    : keys_(std::move(keys)),
      touch_(touch),
      xAxis_{0, std::max(touch.screenWidth - 1, 0)},
      yAxis_{0, std::max(touch.screenHeight - 1, 0)} {}

void InputMapper::setAxes(AxisRange x, AxisRange y) {
    xAxis_ = x;
    yAxis_ = y;
}

int InputMapper::activeContacts() const {
    return static_cast<int>(std::count_if(slots_.begin(), slots_.end(),
                                          [](const Slot& s) { return s.trackingId >= 0; }));
}

int InputMapper::toScreenX(int raw) const {
    const int span = std::max(xAxis_.max - xAxis_.min, 1);
    return static_cast<int>(static_cast<std::int64_t>(raw - xAxis_.min) * (touch_.screenWidth - 1) /
                            span);
}

int InputMapper::toScreenY(int raw) const {
    const int span = std::max(yAxis_.max - yAxis_.min, 1);
    return static_cast<int>(static_cast<std::int64_t>(raw - yAxis_.min) *
                            (touch_.screenHeight - 1) / span);
}

void InputMapper::feed(const RawInputEvent& e, std::vector<UiEvent>& out) {
    if (e.type == EV_SYN && e.code == SYN_DROPPED) {
        // The kernel's buffer overran: this frame and the state are lost.
        // Contacts are forgotten (no tap is guessed) until the next report.
        dropping_ = true;
        ++dropped_;
        for (auto& s : slots_) s = Slot{};
        return;
    }
    if (dropping_) {
        if (e.type == EV_SYN && e.code == SYN_REPORT) dropping_ = false;
        return;
    }
    if (e.type == EV_KEY) {
        if (e.value == 0) return;  // releases carry no action
        if (const auto action = keys_.action(e.code))
            out.push_back(UiEvent{*action, e.timestampNs, e.code, e.value == 2, false, 0, 0});
        return;
    }
    if (e.type == EV_ABS && touch_.screenWidth > 0) {
        switch (e.code) {
            case ABS_MT_SLOT: currentSlot_ = e.value; return;
            case ABS_MT_TRACKING_ID:
                if (currentSlot_ >= 0 && currentSlot_ < kSlots) {
                    auto& s = slots_[static_cast<std::size_t>(currentSlot_)];
                    s.idChanged = true;
                    s.newId = e.value;
                    pendingX_[static_cast<std::size_t>(currentSlot_)] = s.x;
                    pendingY_[static_cast<std::size_t>(currentSlot_)] = s.y;
                }
                return;
            case ABS_MT_POSITION_X:
                if (currentSlot_ >= 0 && currentSlot_ < kSlots)
                    slots_[static_cast<std::size_t>(currentSlot_)].x = toScreenX(e.value);
                return;
            case ABS_MT_POSITION_Y:
                if (currentSlot_ >= 0 && currentSlot_ < kSlots)
                    slots_[static_cast<std::size_t>(currentSlot_)].y = toScreenY(e.value);
                return;
            default: return;
        }
    }
    if (e.type == EV_SYN && e.code == SYN_REPORT) commit(e.timestampNs, out);
}

void InputMapper::commit(std::int64_t timestampNs, std::vector<UiEvent>& out) {
    for (int i = 0; i < kSlots; ++i) {
        Slot& s = slots_[static_cast<std::size_t>(i)];
        if (s.idChanged) {
            s.idChanged = false;
            if (s.trackingId >= 0) {
                // The contact ended (-1) or was replaced by a new one in the same
                // frame; the old one lifted where it was last reported.
                Slot old = s;
                old.x = pendingX_[static_cast<std::size_t>(i)];
                old.y = pendingY_[static_cast<std::size_t>(i)];
                lifted(i, old, timestampNs, out);
            }
            s.trackingId = s.newId;
            if (s.trackingId >= 0) {
                s.startX = s.x;
                s.startY = s.y;
                s.startNs = timestampNs;
                s.maxMove = 0;
            }
        }
        if (s.trackingId >= 0) {
            s.maxMove = std::max({s.maxMove, std::abs(s.x - s.startX), std::abs(s.y - s.startY)});
        }
    }
}

void InputMapper::lifted(int slot, const Slot& s, std::int64_t timestampNs,
                         std::vector<UiEvent>& out) const {
    const int moved = std::max({s.maxMove, std::abs(s.x - s.startX), std::abs(s.y - s.startY)});
    if (moved > touch_.tapMaxMovePx || timestampNs - s.startNs > touch_.tapMaxNs) return;
    UiEvent ui{UiAction::Tap, timestampNs, static_cast<std::uint16_t>(slot), false, true, s.x, s.y};
    const double barTop = touch_.screenHeight * (1.0 - touch_.softKeyBar);
    if (touch_.softKeyBar > 0 && s.y >= barTop)
        ui.action = s.x < touch_.screenWidth / 2 ? UiAction::Cancel : UiAction::Confirm;
    out.push_back(ui);
}

EvdevDevice::EvdevDevice(const std::string& path)
    : path_(path), fd_(::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)) {
    if (fd_.get() < 0) throw Error::fromErrno("cannot open input device " + path, errno);
    char name[256] = {};
    if (ioctl(fd_.get(), EVIOCGNAME(sizeof(name) - 1), name) < 0)
        throw Error::fromErrno(path + ": EVIOCGNAME (not an evdev device?)", errno);
    name_ = name;
    input_absinfo x{}, y{};
    if (ioctl(fd_.get(), EVIOCGABS(ABS_MT_POSITION_X), &x) == 0 &&
        ioctl(fd_.get(), EVIOCGABS(ABS_MT_POSITION_Y), &y) == 0 && x.maximum > x.minimum) {
        multitouch_ = true;
        x_ = {x.minimum, x.maximum};
        y_ = {y.minimum, y.maximum};
    }
}

bool EvdevDevice::read(std::vector<RawInputEvent>& out) {
    input_event events[64];
    for (;;) {
        const ssize_t n = ::read(fd_.get(), events, sizeof(events));
        if (n < 0) {
            if (errno == EAGAIN || errno == EINTR) return true;
            if (errno == ENODEV) return false;
            throw Error::fromErrno("cannot read " + path_, errno);
        }
        const auto count = static_cast<std::size_t>(n) / sizeof(input_event);
        for (std::size_t i = 0; i < count; ++i) {
            const input_event& e = events[i];
            out.push_back({static_cast<std::int64_t>(e.input_event_sec) * 1'000'000'000 +
                               static_cast<std::int64_t>(e.input_event_usec) * 1000,
                           e.type, e.code, e.value});
        }
        if (count < std::size(events)) return true;
    }
}

std::vector<std::string> findInputDevices(const std::string& nameContains) {
    std::vector<std::string> paths;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator("/dev/input", ec)) {
        const std::string file = entry.path().filename().string();
        if (file.rfind("event", 0) != 0) continue;
        try {
            const EvdevDevice dev(entry.path().string());
            if (nameContains.empty() || dev.name().find(nameContains) != std::string::npos)
                paths.push_back(entry.path().string());
        } catch (const Error&) {
            // Devices we may not open are not ours.
        }
    }
    std::sort(paths.begin(), paths.end());
    return paths;
}

}  // namespace marq::hal
