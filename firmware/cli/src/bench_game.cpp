// `marq bench game`: the hotspot engine at a game's size (issue bar: 50
// teams x 40 hotspots = 2,000 instances on the ECMAScript data model; load
// under 200 ms, dispatch p99 under 100 us, everything under 64 MiB). Two
// parts: the interpreter alone (chart::Runtime: load, dispatch, memory,
// snapshot), then the game server on an in-memory shared state (every
// macrostep saved as one batch, as marq-gamed does on marq-stated).

#include <malloc.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "bench_common.h"
#include "commands.h"
#include "marq/base/command_line.h"
#include "marq/base/error.h"
#include "marq/chart/chart.h"
#include "marq/chart/runtime.h"
#include "marq/game/game_server.h"
#include "marq/game/layout.h"

namespace marq::app {
namespace {

using Clock = std::chrono::steady_clock;

// A quiz hotspot (the shape of the thesis' Figure 6.5 without its device
// commands): intro, a question, right or wrong, closing, and round again.
constexpr const char* kQuiz = R"SCXML(<?xml version="1.0" encoding="UTF-8"?>
<scxml xmlns="http://www.w3.org/2005/07/scxml" version="1.0" datamodel="ecmascript"
       name="quiz" initial="intro">
  <datamodel>
    <data id="score" expr="0"/>
    <data id="tries" expr="0"/>
    <data id="answers" expr="[]"/>
  </datamodel>
  <state id="intro">
    <transition event="CLIENT_Action" cond="CLIENT_Action('ok')" target="question"/>
  </state>
  <state id="question">
    <onentry><assign location="tries" expr="tries + 1"/></onentry>
    <transition event="CLIENT_Action" cond="_event.data.choice === 2" target="right">
      <assign location="score" expr="score + 10"/>
    </transition>
    <transition event="CLIENT_Action" target="wrong">
      <script>answers.push(_event.data.choice); if (answers.length > 4) answers.shift();</script>
    </transition>
  </state>
  <state id="wrong"><transition event="CLIENT_Action" target="question"/></state>
  <state id="right"><transition event="CLIENT_Action" target="intro"/></state>
</scxml>
)SCXML";

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double usSince(Clock::time_point start) {
    return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
}

/// Resident set size of this process, in bytes (/proc/self/statm).
std::size_t residentBytes() {
    std::ifstream statm("/proc/self/statm");
    std::size_t size = 0, resident = 0;
    statm >> size >> resident;
    return resident * static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
}

std::size_t mallocBytes() { return mallinfo2().uordblks; }

void row(const std::string& what, const std::string& value, const std::string& bar) {
    std::printf("| %-62s | %14s | %-12s |\n", what.c_str(), value.c_str(), bar.c_str());
}

std::string number(const char* format, double v) {
    char text[64];
    std::snprintf(text, sizeof text, format, v);
    return text;
}

std::string verdict(double value, double bar) {
    return (value < bar ? "ok, < " : "OVER ") + number("%g", bar);
}

chart::Event answer(std::mt19937& rng) {
    chart::Event e;
    e.name = (rng() % 4 == 0) ? "CLIENT_Action.ok" : "CLIENT_Action";
    e.data = {{"choice", static_cast<int>(rng() % 4)}};
    return e;
}

void interpreter(const std::filesystem::path& chartFile, int teams, int hotspots, int events) {
    const int n = teams * hotspots;
    const std::size_t rssBefore = residentBytes();
    const std::size_t mallocBefore = mallocBytes();
    const Clock::time_point loadStart = Clock::now();
    const chart::Chart quiz = chart::loadChart(chartFile);
    chart::Runtime runtime;
    std::vector<std::string> sessions;
    sessions.reserve(static_cast<std::size_t>(n));
    for (int t = 0; t < teams; ++t)
        for (int h = 0; h < hotspots; ++h)
            sessions.push_back(runtime.start(
                quiz, game::instanceKey("t" + std::to_string(t), "h" + std::to_string(h))));
    runtime.run();
    const double loadMs = msSince(loadStart);
    row("load: chart parsed, " + std::to_string(n) + " instances started and settled, ms",
        number("%.1f", loadMs), verdict(loadMs, 200));

    std::mt19937 rng(7);
    std::vector<double> dispatch;
    dispatch.reserve(static_cast<std::size_t>(events));
    for (int i = 0; i < events; ++i) {
        const std::string& s = sessions[rng() % sessions.size()];
        chart::Event e = answer(rng);
        const Clock::time_point t0 = Clock::now();
        runtime.send(s, std::move(e));
        runtime.step(s);
        dispatch.push_back(usSince(t0));
    }
    const double p50 = percentileOf(dispatch, 0.5), p99 = percentileOf(dispatch, 0.99);
    row("dispatch: one event, one macrostep (" + std::to_string(events) + " events), p50 us",
        number("%.1f", p50), "");
    row("dispatch p99, us", number("%.1f", p99), verdict(p99, 100));
    if (!runtime.errors().empty()) throw Error("the quiz raised " + runtime.errors().front());

    const double perInstance =
        static_cast<double>(mallocBytes() - mallocBefore) / static_cast<double>(n);
    row("memory per instance (malloc, Duktape heap included), KiB",
        number("%.2f", perInstance / 1024), "");
    row("  of it in the shared Duktape heap, KiB",
        number("%.2f", static_cast<double>(runtime.dataModelHeapBytes()) / n / 1024), "");
    const double rssMiB = static_cast<double>(residentBytes()) / (1 << 20);
    row("process resident with " + std::to_string(n) + " instances, MiB", number("%.1f", rssMiB),
        verdict(rssMiB, 64));
    row("  grown by the instances, MiB",
        number("%.1f", static_cast<double>(residentBytes() - rssBefore) / (1 << 20)), "");

    std::vector<double> snap;
    snap.reserve(sessions.size());
    std::size_t bytes = 0;
    for (const std::string& s : sessions) {
        const Clock::time_point t0 = Clock::now();
        const std::string text = runtime.snapshot(s).dump();
        snap.push_back(usSince(t0));
        bytes += text.size();
    }
    row("snapshot of one instance (to JSON text), p50 us", number("%.1f", percentileOf(snap, 0.5)),
        "");
    row("snapshot p99, us", number("%.1f", percentileOf(snap, 0.99)), "");
    row("snapshot size, bytes per instance", number("%.0f", static_cast<double>(bytes) / n), "");
    const Clock::time_point restoreStart = Clock::now();
    chart::Runtime resumed;
    for (const std::string& s : sessions) resumed.restore(quiz, {}, runtime.snapshot(s));
    row("restore of all " + std::to_string(n) + " instances (a restart), ms",
        number("%.1f", msSince(restoreStart)), "");
}

void server(const std::filesystem::path& folder, int teams, int hotspots, int events) {
    game::LocalGameState state;  // in memory: the cost of the batches, not of a disk
    std::string xml =
        "<Game name=\"bench\"><Charts><Chart id=\"quiz\" src=\"quiz.scxml\"/>"
        "</Charts><Hotspots>";
    for (int h = 0; h < hotspots; ++h)
        xml += "<Hotspot id=\"h" + std::to_string(h) + "\" chart=\"quiz\"/>";
    xml += "</Hotspots><Teams>";
    for (int t = 0; t < teams; ++t) xml += "<Team id=\"t" + std::to_string(t) + "\"/>";
    xml += "</Teams></Game>";
    net::Operation add;
    add.kind = net::OpKind::AddElement;
    add.xpath = "/";
    add.value = xml;
    if (!state.change(std::span<const net::Operation>(&add, 1)).ok())
        throw Error("cannot configure the bench game");
    game::GameServer gameServer(state, game::ServerOptions{folder, {}});
    const Clock::time_point loadStart = Clock::now();
    gameServer.load();
    gameServer.turn();
    const int n = teams * hotspots;
    row("game server: load and first macrostep of " + std::to_string(n) +
            " instances, each saved, ms",
        number("%.1f", msSince(loadStart)), "");
    std::mt19937 rng(11);
    std::vector<double> perEvent;
    const int rounds = events / 20;
    for (int r = 0; r < rounds; ++r) {
        const std::string key = game::instanceKey("t" + std::to_string(rng() % teams),
                                                  "h" + std::to_string(rng() % hotspots));
        gameServer.post(key, answer(rng));
        const Clock::time_point t0 = Clock::now();
        const game::TurnReport report = gameServer.turn();
        if (report.inboxEvents != 1)
            throw Error("a turn took " + std::to_string(report.inboxEvents) + " events");
        perEvent.push_back(usSince(t0));
    }
    row("game server: turn taking one inbox event, saved (" + std::to_string(rounds) +
            " events), p50 us",
        number("%.0f", percentileOf(perEvent, 0.5)), "");
    row("game server turn p99, us", number("%.0f", percentileOf(perEvent, 0.99)), "");
    row("process resident after the game server, MiB",
        number("%.1f", static_cast<double>(residentBytes()) / (1 << 20)), "");
}

}  // namespace

int benchGame(int argc, char** argv) {
    ArgParser args("marq bench game",
                   "The hotspot engine at a game's size: a quiz chart (ECMAScript) for every team\n"
                   "and hotspot; load time, dispatch p50/p99, memory per instance and snapshot\n"
                   "cost of the interpreter, then the game server saving every macrostep in an\n"
                   "in-memory shared state.");
    args.integerOption("teams", "N", "teams (default 50)");
    args.integerOption("hotspots", "N", "hotspots (default 40)");
    args.integerOption("events", "N", "events dispatched (default 20000)");
    if (!args.parse(argc, argv)) return kExitOk;
    const int teams = static_cast<int>(args.integer("teams", 50));
    const int hotspots = static_cast<int>(args.integer("hotspots", 40));
    const int events = static_cast<int>(args.integer("events", 20000));
    if (teams < 1 || hotspots < 1 || events < 20) {
        std::fprintf(stderr,
                     "marq bench game: --teams and --hotspots at least 1, --events at least 20\n");
        return kExitUsage;
    }
    std::fputs(benchHeader("game", argc, argv).c_str(), stdout);
    std::printf("| %-62s | %14s | %-12s |\n", "what", "value", "bar");
    std::printf("|%s|%s|%s|\n", std::string(64, '-').c_str(), std::string(16, '-').c_str(),
                std::string(14, '-').c_str());
    const std::filesystem::path folder =
        std::filesystem::temp_directory_path() / ("marq-bench-game-" + std::to_string(::getpid()));
    try {
        std::filesystem::create_directories(folder);
        std::ofstream(folder / "quiz.scxml") << kQuiz;
        interpreter(folder / "quiz.scxml", teams, hotspots, events);
        server(folder, teams, hotspots, events);
    } catch (const Error& e) {
        std::filesystem::remove_all(folder);
        std::fprintf(stderr, "marq bench game: %s\n", e.what());
        return kExitFailure;
    }
    std::filesystem::remove_all(folder);
    return kExitOk;
}

}  // namespace marq::app
