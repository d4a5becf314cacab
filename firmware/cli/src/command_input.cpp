// marq input: shows what the board's keys and touch screen do — evdev
// events through the board's key map and the multitouch (protocol B) tap
// recogniser, printed as UI actions.

#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "marq/base/clock.h"
#include "marq/base/command_line.h"
#include "marq/base/error.h"
#include "marq/base/event_loop.h"
#include "marq/hal/board.h"
#include "marq/hal/input.h"

namespace marq::app {
namespace {

int inputWatch(int argc, char** argv) {
    ArgParser args("marq input watch",
                   "Prints the UI action of every key press and touch tap on the board's input\n"
                   "devices (board file: input.keys_device / input.touch_device, matched by\n"
                   "device name; or --device PATH), one line each:\n"
                   "  action NAME key=KEY_F1 [repeat]\n"
                   "  action NAME touch slot=S x=X y=Y\n"
                   "The left soft key cancels and the right one confirms (thesis 7.5.2); taps\n"
                   "on the soft-key bar at the bottom of the screen do the same. First prints\n"
                   "'watching PATH (NAME)...'. Ends after --count actions, --timeout-ms,\n"
                   "on SIGTERM/SIGINT or when a device goes away.");
    args.option("board", "FILE", "board file with the key map and touch screen (required)");
    args.option("device", "PATH", "an evdev device instead of the board's (repeatable: A,B)");
    args.integerOption("count", "N", "stop after N actions", 0);
    args.integerOption("timeout-ms", "MS", "stop after MS milliseconds", 0);
    if (!args.parse(argc, argv)) return kExitOk;
    const auto boardFile = args.value("board");
    if (!boardFile) throw args.usageError("marq input watch needs --board FILE (its key map)");
    const hal::BoardFile board = hal::loadBoardFile(*boardFile);

    std::vector<std::string> paths;
    if (args.has("device")) {
        paths = args.list("device", "an evdev device path");
    } else {
        for (const auto& name : {board.input.keysDevice, board.input.touchDevice}) {
            if (name.empty()) continue;
            const auto found = hal::findInputDevices(name);
            if (found.empty())
                throw Error("no input device named '" + name + "' (board " + board.name + ")");
            paths.insert(paths.end(), found.begin(), found.end());
        }
    }
    if (paths.empty()) throw Error("board " + board.name + " names no input devices");

    std::vector<std::unique_ptr<hal::EvdevDevice>> devices;
    std::vector<hal::InputMapper> mappers;
    devices.reserve(paths.size());
    mappers.reserve(paths.size());
    std::string watching = "watching";
    for (const auto& p : paths) {
        auto dev = std::make_unique<hal::EvdevDevice>(p);
        mappers.emplace_back(board.input.keys, board.input.touch);
        if (dev->hasMultitouch()) mappers.back().setAxes(dev->xAxis(), dev->yAxis());
        watching +=
            " " + p + " (" + dev->name() + (dev->hasMultitouch() ? ", multitouch" : "") + ")";
        devices.push_back(std::move(dev));
    }
    std::printf("%s\n", watching.c_str());
    std::fflush(stdout);

    const long count = args.integer("count", 0);
    const long timeoutMs = args.integer("timeout-ms", 0);
    const std::int64_t until =
        timeoutMs > 0 ? monotonicNs() + static_cast<std::int64_t>(timeoutMs) * 1'000'000 : -1;
    // One wait for the devices and the stop eventfd SIGTERM/SIGINT write.
    EventLoop loop;
    loop.stopOnSignals();
    for (const auto& d : devices) loop.watch(d->fd());
    std::vector<hal::RawInputEvent> events;
    std::vector<hal::UiEvent> actions;
    long seen = 0;
    while (count <= 0 || seen < count) {
        std::chrono::milliseconds wait = EventLoop::kForever;
        if (until >= 0) {
            const std::int64_t left = until - monotonicNs();
            if (left <= 0) break;
            wait = std::chrono::milliseconds((left + 999'999) / 1'000'000);
        }
        if (loop.wait(wait).stop) break;
        for (std::size_t i = 0; i < devices.size(); ++i) {
            if (!loop.readable(i)) continue;
            events.clear();
            const bool alive = devices[i]->read(events);
            actions.clear();
            for (const auto& e : events) mappers[i].feed(e, actions);
            for (const auto& a : actions) {
                if (a.fromTouch)
                    std::printf("action %s touch slot=%u x=%d y=%d\n",
                                std::string(uiKeyName(a.action)).c_str(), a.code, a.x, a.y);
                else
                    std::printf("action %s key=%s%s\n", std::string(uiKeyName(a.action)).c_str(),
                                hal::keyName(a.code).c_str(), a.repeat ? " repeat" : "");
                ++seen;
            }
            std::fflush(stdout);
            if (!alive) {
                std::printf("gone %s\n", devices[i]->path().c_str());
                return 0;
            }
        }
    }
    return 0;
}

}  // namespace

int commandInput(int argc, char** argv) {
    ArgParser args("marq input", "The board's keys and touch screen as the UI sees them.");
    args.command("watch", "print the UI action of every key press and touch tap");
    if (!args.parse(argc, argv)) return kExitOk;
    return inputWatch(args.commandArgc(), args.commandArgv());
}

}  // namespace marq::app
