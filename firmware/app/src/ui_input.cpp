#include "marq/app/ui_input.h"

#include <filesystem>
#include <system_error>

#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "marq/base/log.h"

namespace marq::app {
namespace {

// Enough for a burst of autorepeats and a multitouch frame between two
// frames; more only grows the vectors (once).
constexpr std::size_t kReserved = 256;

}  // namespace

gfx::ui::UiInput uiInputFor(const hal::UiEvent& event) {
    // hal's actions and the widget layer's keys are one vocabulary (marq/base/ui_key.h).
    return {event.action, event.repeat, event.x, event.y};
}

UiInputMapper::UiInputMapper(hal::KeyMap keys, hal::TouchConfig touch)
    : mapper_(std::move(keys), touch), touch_(touch) {
    actions_.reserve(kReserved);
}

void UiInputMapper::setPictureSize(int width, int height) {
    pictureWidth_ = width;
    pictureHeight_ = height;
}

void UiInputMapper::feed(const hal::RawInputEvent& event, std::vector<gfx::ui::UiInput>& out) {
    actions_.clear();
    mapper_.feed(event, actions_);
    for (const hal::UiEvent& a : actions_) {
        gfx::ui::UiInput in = uiInputFor(a);
        if (a.fromTouch && pictureWidth_ > 0 && touch_.screenWidth > 0 && touch_.screenHeight > 0) {
            in.x = static_cast<int>(static_cast<std::int64_t>(in.x) * pictureWidth_ /
                                    touch_.screenWidth);
            in.y = static_cast<int>(static_cast<std::int64_t>(in.y) * pictureHeight_ /
                                    touch_.screenHeight);
        }
        out.push_back(in);
    }
}

EvdevUiInput::EvdevUiInput(const hal::BoardFile& board, const std::vector<std::string>& devicePaths,
                           int pictureWidth, int pictureHeight)
    : keys_(board.input.keys),
      touch_(board.input.touch),
      pictureWidth_(pictureWidth),
      pictureHeight_(pictureHeight),
      boardName_(board.name) {
    for (const auto& path : devicePaths) wanted_.push_back({"", path});
    if (wanted_.empty()) {
        for (const auto& name : {board.input.keysDevice, board.input.touchDevice})
            if (!name.empty()) wanted_.push_back({name, ""});
    }
    if (wanted_.empty()) {
        throw Error::inFile(board.file,
                            "input: the board names no keys_device or touch_device "
                            "(and input.devices gives none)");
    }
    raw_.reserve(kReserved);
    attachMissing(true);
    for (const Wanted& w : wanted_) {
        if (w.found) continue;
        if (!w.name.empty()) {
            MARQ_LOG(Warning) << board.file.string() << ": input: no input device named '" << w.name
                              << "' yet (board " << boardName_ << "); looking for it every "
                              << kRescanNs / 1'000'000'000 << " s";
        } else {
            MARQ_LOG(Warning) << "input: " << w.path << " is not there yet; looking for it every "
                              << kRescanNs / 1'000'000'000 << " s";
        }
    }
    nextScanNs_ = monotonicNs() + kRescanNs;
}

void EvdevUiInput::attachMissing(bool atStart) {
    missing_ = 0;
    for (std::size_t i = 0; i < wanted_.size(); ++i) {
        if (wanted_[i].found) continue;
        if (!wanted_[i].name.empty()) {
            for (const auto& path : hal::findInputDevices(wanted_[i].name))
                attach(path, i, atStart);
        } else if (std::error_code ec; std::filesystem::exists(wanted_[i].path, ec)) {
            attach(wanted_[i].path, i, atStart);
        }
        if (!wanted_[i].found) ++missing_;
    }
}

void EvdevUiInput::attach(const std::string& path, std::size_t wanted, bool atStart) {
    for (const Device& d : devices_)
        if (d.device->path() == path) return;
    std::unique_ptr<hal::EvdevDevice> device;
    try {
        device = std::make_unique<hal::EvdevDevice>(path);
    } catch (const Error& e) {
        // At start this is the configuration's error (a path that is no
        // evdev device, a unit without access); later a device that went
        // away again between the scan and the open.
        if (atStart) throw;
        MARQ_LOG(Warning) << "input: " << e.what();
        return;
    }
    UiInputMapper mapper(keys_, touch_);
    if (device->hasMultitouch()) mapper.setAxes(device->xAxis(), device->yAxis());
    mapper.setPictureSize(pictureWidth_, pictureHeight_);
    if (!atStart) {
        MARQ_LOG(Notice) << "input: " << path << " (" << device->name() << ") connected";
    }
    devices_.push_back({std::move(device), std::move(mapper), wanted});
    wanted_[wanted].found = true;
}

void EvdevUiInput::dropGone() {
    for (auto d = devices_.begin(); d != devices_.end();) {
        if (d->device) {
            ++d;
            continue;
        }
        const std::size_t wanted = d->wanted;
        d = devices_.erase(d);
        bool another = false;
        for (const Device& other : devices_) another = another || other.wanted == wanted;
        if (!another && wanted_[wanted].found) {
            wanted_[wanted].found = false;
            ++missing_;
        }
    }
}

void EvdevUiInput::take(std::vector<gfx::ui::UiInput>& out) {
    bool gone = false;
    for (Device& d : devices_) {
        raw_.clear();
        if (!d.device->read(raw_)) {
            // Unplugged: the UI goes on without it until it is back.
            MARQ_LOG(Warning) << d.device->path()
                              << ": input device gone; looking for it again every "
                              << kRescanNs / 1'000'000'000 << " s";
            d.device.reset();
            gone = true;
            continue;
        }
        for (const hal::RawInputEvent& e : raw_) d.mapper.feed(e, out);
    }
    if (!gone && missing_ == 0) return;  // every wanted device is open
    const std::int64_t now = monotonicNs();
    if (gone) {
        dropGone();
        nextScanNs_ = now + kRescanNs;
    }
    if (missing_ > 0 && now >= nextScanNs_) {
        attachMissing(false);
        nextScanNs_ = now + kRescanNs;
    }
}

std::string EvdevUiInput::describe() const {
    std::string text;
    const auto add = [&text](const std::string& part) {
        text += (text.empty() ? "" : ", ") + part;
    };
    for (const Device& d : devices_) add(d.device->path() + " (" + d.device->name() + ")");
    for (const Wanted& w : wanted_) {
        if (w.found) continue;
        add(w.name.empty() ? "waiting for " + w.path : "waiting for '" + w.name + "'");
    }
    return text;
}

}  // namespace marq::app
