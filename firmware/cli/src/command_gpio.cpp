// marq gpio: GPIO lines for staff and field engineers — list the chips and
// the board's lines, read inputs, drive outputs, watch debounced changes,
// and drive a board's outputs to their safe state (the exhibit service's
// ExecStopPost).

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "commands.h"
#include "marq/base/clock.h"
#include "marq/base/command_line.h"
#include "marq/base/error.h"
#include "marq/base/event_loop.h"
#include "marq/base/unique_fd.h"
#include "marq/hal/board.h"
#include "marq/hal/gpio.h"

namespace marq::app {
namespace {

void addCommonOptions(ArgParser& args) {
    args.option("board", "FILE", "board file (bsp/boards/*.yaml) naming the lines");
    args.option("chip", "CHIP", "chip for bare offsets (gpiochipN, /dev/gpiochipN or a label)");
    args.flag("active-low", "lines given by address (not by the board) are active-low");
}

std::optional<hal::BoardFile> boardOf(const ArgParser& args) {
    if (const auto file = args.value("board")) return hal::loadBoardFile(*file);
    return std::nullopt;
}

hal::LineSpec lineOf(const std::string& text, const std::optional<hal::BoardFile>& board,
                     const ArgParser& args) {
    if (board) {
        for (const auto& l : board->lines)
            if (l.name == text) return l;
    }
    hal::LineSpec spec;
    if (const auto chip = args.value("chip"); chip && text.find(':') == std::string::npos) {
        spec = hal::parseLineAddress(*chip + ":" + text);
    } else {
        if (board && text.find(':') == std::string::npos) board->line(text);  // names the lines
        spec = hal::parseLineAddress(text);
    }
    spec.name = text;
    spec.activeLow = args.has("active-low");
    return spec;
}

bool parseValue(const std::string& text, const std::string& line) {
    if (text == "1" || text == "active" || text == "on") return true;
    if (text == "0" || text == "inactive" || text == "off") return false;
    throw UsageError("value of '" + line + "' must be 1, 0, active, inactive, on or off, got '" +
                     text + "'");
}

int gpioList(int argc, char** argv) {
    ArgParser args("marq gpio list",
                   "Lists the GPIO chips and their lines (name, direction, consumer); with\n"
                   "--board, the board's lines, where they resolve to and who holds them.");
    addCommonOptions(args);
    if (!args.parse(argc, argv)) return kExitOk;
    std::printf("backend: %s\n", hal::gpioBackendName().c_str());
    const auto board = boardOf(args);
    if (board) {
        std::printf("board %s: %zu lines\n", board->name.c_str(), board->lines.size());
        for (const auto& l : board->lines) {
            const bool out = l.direction == hal::LineDirection::Output;
            std::string where;
            try {
                const hal::LineAddress a = hal::resolveLine(l);
                where = a.chipPath + ":" + std::to_string(a.offset);
                for (const auto& c : hal::listGpioChips()) {
                    if (c.path != a.chipPath) continue;
                    const auto& info = c.lines.at(a.offset);
                    if (info.used) where += " [used by '" + info.consumer + "']";
                }
            } catch (const Error& e) {
                where = std::string("unresolved: ") + e.what();
            }
            std::printf("  %-18s %-6s%s%s %s  (%s)\n", l.name.c_str(), out ? "output" : "input",
                        l.activeLow ? " active-low" : "",
                        out ? (l.safeValue ? " safe=active" : " safe=inactive") : "", where.c_str(),
                        l.description.c_str());
        }
        return 0;
    }
    const auto chips = hal::listGpioChips();
    if (chips.empty()) std::printf("no GPIO chips\n");
    for (const auto& c : chips) {
        std::printf("%s [%s] %zu lines\n", c.name.c_str(), c.label.c_str(), c.lines.size());
        for (const auto& l : c.lines) {
            std::printf("  line %3u: %-16s %-6s%s%s\n", l.offset,
                        l.name.empty() ? "-" : l.name.c_str(), l.output ? "output" : "input",
                        l.activeLow ? " active-low" : "",
                        l.used ? (" [used by '" + l.consumer + "']").c_str() : "");
        }
    }
    return 0;
}

int gpioGet(int argc, char** argv) {
    ArgParser args("marq gpio get", "Reads input lines once and prints 'LINE VALUE' per line.");
    addCommonOptions(args);
    args.positional("LINE", "a board line or a line address", true, true);
    if (!args.parse(argc, argv)) return kExitOk;
    const auto board = boardOf(args);
    std::vector<hal::LineSpec> specs;
    for (const auto& text : args.positionals()) {
        hal::LineSpec spec = lineOf(text, board, args);
        if (spec.direction == hal::LineDirection::Output)
            throw Error("line '" + text +
                        "' is an output of the board; requesting it as an input would release "
                        "what it drives ('marq gpio list' shows who holds it)");
        specs.push_back(std::move(spec));
    }
    hal::GpioLines lines(std::move(specs), "marq-gpio");
    for (std::size_t i = 0; i < lines.specs().size(); ++i)
        std::printf("%s %d\n", lines.specs()[i].name.c_str(), lines.read(i) ? 1 : 0);
    return 0;
}

int gpioSet(int argc, char** argv) {
    ArgParser args("marq gpio set",
                   "Drives output lines. When marq exits the kernel releases them; what a\n"
                   "released pin does depends on the board (docs/hal.md: safe outputs), so\n"
                   "--hold keeps them driven until SIGTERM/SIGINT and --hold-ms for a time.");
    addCommonOptions(args);
    args.flag("hold", "keep the lines driven until SIGTERM or SIGINT");
    args.integerOption("hold-ms", "MS", "keep the lines driven for MS milliseconds", 0);
    args.positional("LINE=VALUE", "a board line or line address and 1/0/active/inactive", true,
                    true);
    if (!args.parse(argc, argv)) return kExitOk;
    const auto board = boardOf(args);
    std::vector<hal::LineSpec> specs;
    std::vector<bool> values;
    for (const auto& text : args.positionals()) {
        const auto eq = text.rfind('=');
        if (eq == std::string::npos) throw args.usageError("'" + text + "' must be LINE=VALUE");
        hal::LineSpec spec = lineOf(text.substr(0, eq), board, args);
        const bool value = parseValue(text.substr(eq + 1), spec.name);
        if (spec.direction == hal::LineDirection::Input && board &&
            board->lines.end() != std::find_if(board->lines.begin(), board->lines.end(),
                                               [&](const auto& l) { return l.name == spec.name; }))
            throw Error("line '" + spec.name + "' is an input of the board; it cannot be driven");
        if (spec.direction == hal::LineDirection::Input) {
            // An address given on the command line: an output whose safe
            // state is the value asked for (nothing else is known about it).
            spec.direction = hal::LineDirection::Output;
            spec.safeValue = value;
        }
        specs.push_back(std::move(spec));
        values.push_back(value);
    }
    // A signal ends the wait: it writes the event loop's stop eventfd, which
    // the line waits poll too, so the lines are driven safe and released on
    // the way out.
    EventLoop stop;
    stop.stopOnSignals();
    hal::GpioLines lines(std::move(specs), "marq-gpio");
    for (std::size_t i = 0; i < values.size(); ++i) {
        lines.set(i, values[i]);
        std::printf("%s %d\n", lines.specs()[i].name.c_str(), values[i] ? 1 : 0);
    }
    std::fflush(stdout);
    const long holdMs = args.integer("hold-ms", 0);
    if (args.has("hold") || holdMs > 0) {
        const std::int64_t until =
            args.has("hold") ? -1 : monotonicNs() + static_cast<std::int64_t>(holdMs) * 1'000'000;
        while (!stop.stopRequested()) {
            const std::int64_t left = until < 0 ? -1 : until - monotonicNs();
            if (until >= 0 && left <= 0) break;
            lines.wait(left, stop.stopFd());
        }
    }
    // Lines set by address keep their value until released (their "safe"
    // value is the one set); board lines go back to their safe state.
    if (board) lines.setSafe();
    return 0;
}

int gpioWatch(int argc, char** argv) {
    ArgParser args("marq gpio watch",
                   "Prints one line per debounced change of the inputs:\n"
                   "  change LINE VALUE edges=N bounce_ms=B latency_ms=L\n"
                   "(N edges since the last change, B from the first to the last edge, L from\n"
                   "the first edge to the report). First prints 'watching LINE=VALUE...'.\n"
                   "Ends on SIGTERM/SIGINT, after --count changes or --timeout-ms.");
    addCommonOptions(args);
    args.numberOption("debounce-ms", "MS", "debounce period (default: the board's, else 20)", 0);
    args.integerOption("count", "N", "stop after N changes", 0);
    args.integerOption("timeout-ms", "MS", "stop after MS milliseconds", 0);
    args.positional("LINE", "a board input or a line address", true, true);
    if (!args.parse(argc, argv)) return kExitOk;
    const auto board = boardOf(args);
    std::vector<hal::LineSpec> specs;
    for (const auto& text : args.positionals()) {
        hal::LineSpec spec = lineOf(text, board, args);
        if (spec.direction == hal::LineDirection::Output)
            throw Error("line '" + text + "' is an output; watch reads inputs");
        const bool fromBoard = spec.debounceNs > 0;
        if (args.value("debounce-ms"))
            spec.debounceNs = static_cast<std::int64_t>(args.number("debounce-ms", 20) * 1'000'000);
        else if (!fromBoard)
            spec.debounceNs = 20'000'000;
        specs.push_back(std::move(spec));
    }
    // A signal ends the wait: it writes the event loop's stop eventfd, which
    // the line waits poll too, so the lines are driven safe and released on
    // the way out.
    EventLoop stop;
    stop.stopOnSignals();
    hal::GpioLines lines(std::move(specs), "marq-gpio");
    std::string state = "watching";
    for (std::size_t i = 0; i < lines.specs().size(); ++i)
        state += " " + lines.specs()[i].name + "=" + (lines.get(i) ? "1" : "0");
    std::printf("%s\n", state.c_str());
    std::fflush(stdout);

    const long count = args.integer("count", 0);
    const long timeoutMs = args.integer("timeout-ms", 0);
    const std::int64_t until =
        timeoutMs > 0 ? monotonicNs() + static_cast<std::int64_t>(timeoutMs) * 1'000'000 : -1;
    long seen = 0;
    std::uint64_t edgesBefore = 0;
    while (!stop.stopRequested() && (count <= 0 || seen < count)) {
        const std::int64_t left = until < 0 ? -1 : until - monotonicNs();
        if (until >= 0 && left <= 0) break;
        for (const auto& c : lines.wait(left, stop.stopFd())) {
            const std::int64_t now = monotonicNs();
            std::printf(
                "change %s %d edges=%llu bounce_ms=%.1f latency_ms=%.1f\n",
                lines.specs()[c.line].name.c_str(), c.change.level ? 1 : 0,
                static_cast<unsigned long long>(lines.edgeCount() - edgesBefore),
                (c.change.settledNs - lines.specs()[c.line].debounceNs - c.change.firstEdgeNs) /
                    1e6,
                (now - c.change.firstEdgeNs) / 1e6);
            std::fflush(stdout);
            edgesBefore = lines.edgeCount();
            ++seen;
        }
    }
    return 0;
}

int gpioSafe(int argc, char** argv) {
    ArgParser args("marq gpio safe",
                   "Drives every output line of the board to its safe state and exits. The\n"
                   "exhibit service runs it as ExecStopPost, after its daemon ended in any way\n"
                   "(SIGKILL, crash, watchdog): on boards whose released pins keep their level\n"
                   "this is what puts them back; see docs/hal.md.");
    args.option("board", "FILE", "board file (required)");
    if (!args.parse(argc, argv)) return kExitOk;
    const auto board = boardOf(args);
    if (!board) throw args.usageError("marq gpio safe needs --board FILE");
    std::vector<hal::LineSpec> outputs;
    for (const auto& l : board->lines)
        if (l.direction == hal::LineDirection::Output) outputs.push_back(l);
    hal::GpioLines lines(std::move(outputs), "marq-gpio-safe");  // requested at the safe values
    for (std::size_t i = 0; i < lines.specs().size(); ++i)
        std::printf("%s %d\n", lines.specs()[i].name.c_str(), lines.get(i) ? 1 : 0);
    return 0;
}

}  // namespace

int commandGpio(int argc, char** argv) {
    ArgParser args("marq gpio",
                   "GPIO lines for staff and field engineers. LINE is a line of the board file\n"
                   "(--board FILE), or CHIP:OFFSET, CHIP:NAME or a kernel line NAME (CHIP:\n"
                   "gpiochipN, /dev/gpiochipN or the chip's label; --chip CHIP lets a bare\n"
                   "OFFSET stand alone). Values are logical: a board's active-low lines read 1\n"
                   "when their pin is low.");
    args.command("list", "the GPIO chips and their lines; with --board, the board's lines");
    args.command("get", "read inputs: LINE...");
    args.command("set", "drive outputs: LINE=VALUE... (VALUE 1/0, active/inactive)");
    args.command("watch", "print each debounced change of the inputs LINE...");
    args.command("safe", "drive every output of --board to its safe state");
    if (!args.parse(argc, argv)) return kExitOk;
    const std::string& action = args.command();
    argc = args.commandArgc();
    argv = args.commandArgv();
    if (action == "list") return gpioList(argc, argv);
    if (action == "get") return gpioGet(argc, argv);
    if (action == "set") return gpioSet(argc, argv);
    if (action == "watch") return gpioWatch(argc, argv);
    return gpioSafe(argc, argv);
}

}  // namespace marq::app
