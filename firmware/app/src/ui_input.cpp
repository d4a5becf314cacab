#include "marq/app/ui_input.h"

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
                           int pictureWidth, int pictureHeight) {
    std::vector<std::string> paths = devicePaths;
    if (paths.empty()) {
        for (const auto& name : {board.input.keysDevice, board.input.touchDevice}) {
            if (name.empty()) continue;
            const auto found = hal::findInputDevices(name);
            if (found.empty()) {
                throw Error::inFile(board.file, "input: no input device named '" + name +
                                                    "' (board " + board.name + ")");
            }
            paths.insert(paths.end(), found.begin(), found.end());
        }
    }
    if (paths.empty()) {
        throw Error::inFile(board.file,
                            "input: the board names no keys_device or touch_device "
                            "(and input.devices gives none)");
    }
    devices_.reserve(paths.size());
    for (const auto& path : paths) {
        auto device = std::make_unique<hal::EvdevDevice>(path);
        UiInputMapper mapper(board.input.keys, board.input.touch);
        if (device->hasMultitouch()) mapper.setAxes(device->xAxis(), device->yAxis());
        mapper.setPictureSize(pictureWidth, pictureHeight);
        description_ += (description_.empty() ? "" : ", ") + path + " (" + device->name() + ")";
        devices_.push_back({std::move(device), std::move(mapper), false});
    }
    raw_.reserve(kReserved);
}

void EvdevUiInput::take(std::vector<gfx::ui::UiInput>& out) {
    for (Device& d : devices_) {
        if (d.gone) continue;
        raw_.clear();
        if (!d.device->read(raw_)) {
            // Unplugged: the UI goes on without it (the log says once).
            MARQ_LOG(Warning) << d.device->path() << ": input device gone";
            d.gone = true;
        }
        for (const hal::RawInputEvent& e : raw_) d.mapper.feed(e, out);
    }
}

}  // namespace marq::app
