// marq chart: check and run SCXML state charts (firmware/chart) without a
// game server: validation with file:line, and a run on a virtual clock.

#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "commands.h"
#include "marq/base/command_line.h"
#include "marq/chart/chart.h"
#include "marq/chart/runtime.h"

namespace marq::app {
namespace {

/// A chart that loops on delayed sends would run for ever on a virtual
/// clock; an hour of chart time is far beyond any hotspot's timers.
constexpr long kDefaultMaxTimeMs = 3'600'000;

int chartCheck(int argc, char** argv) {
    ArgParser args("marq chart check",
                   "Loads and validates an SCXML chart: unknown elements and attributes, bad\n"
                   "targets, duplicate ids, missing or conflicting attributes. Exits 0 when the\n"
                   "chart is valid, 2 with one 'file:line: problem' line per error on stderr.");
    args.positional("FILE", "the .scxml chart", true);
    if (!args.parse(argc, argv)) return kExitOk;
    try {
        const chart::Chart c = chart::loadChart(args.positionals().front());
        std::printf("%s: ok (%zu states, datamodel %s)\n", c.file().c_str(), c.stateIds().size(),
                    c.dataModel().c_str());
        return kExitOk;
    } catch (const chart::LoadError& e) {
        for (const chart::Diagnostic& d : e.diagnostics())
            std::fprintf(stderr, "%s\n", d.text().c_str());
        return kExitUsage;
    }
}

chart::Event parseEvent(const ArgParser& args, const std::string& text) {
    chart::Event e;
    const auto colon = text.find(':');
    e.name = text.substr(0, colon);
    if (e.name.empty()) throw args.usageError("--event needs a NAME, got '" + text + "'");
    if (colon != std::string::npos) {
        e.data = chart::Json::parse(text.substr(colon + 1), nullptr, false);
        if (e.data.is_discarded())
            throw args.usageError("--event " + e.name + ": the data is not JSON: '" +
                                  text.substr(colon + 1) + "'");
    }
    return e;
}

int chartRun(int argc, char** argv) {
    ArgParser args("marq chart run",
                   "Runs an SCXML chart: it starts and settles, then takes each --event in\n"
                   "order, then its clock runs forward virtually from one delayed <send> to the\n"
                   "next until the chart ends or nothing is left to wait for. Prints the final\n"
                   "configuration, the <log> lines and the errors raised (error.execution,\n"
                   "error.communication). Exits 0 after the run, 2 if the chart is invalid.");
    args.positional("FILE", "the .scxml chart", true);
    args.option("event", "NAME[:JSON]", "an external event, with JSON data").repeatable();
    args.flag("json", "print {\"final\": [...], \"log\": [...], \"errors\": [...]}");
    args.integerOption("max-time", "MS", "stop after this much chart time (default 1 hour)", 0);
    if (!args.parse(argc, argv)) return kExitOk;
    std::vector<chart::Event> events;
    for (const std::string& text : args.values("event")) events.push_back(parseEvent(args, text));
    std::optional<chart::Chart> loaded;
    try {
        loaded = chart::loadChart(args.positionals().front());
    } catch (const chart::LoadError& e) {
        for (const chart::Diagnostic& d : e.diagnostics())
            std::fprintf(stderr, "%s\n", d.text().c_str());
        return kExitUsage;
    }
    const chart::Chart& c = *loaded;
    chart::Runtime runtime;
    const std::string session = runtime.start(c);
    runtime.run();
    for (chart::Event& e : events) {
        runtime.send(session, std::move(e));
        runtime.run();
    }
    const long maxTime = args.integer("max-time", kDefaultMaxTimeMs);
    while (!runtime.finished(session)) {
        const auto next = runtime.nextDeadline();
        if (!next || *next > maxTime) break;
        runtime.advanceTo(*next);
        runtime.run();
    }
    const std::vector<std::string> final = runtime.configuration(session);
    if (args.has("json")) {
        nlohmann::json out{
            {"final", final}, {"log", nlohmann::json::array()}, {"errors", runtime.errors()}};
        for (const chart::LogEntry& l : runtime.log())
            out["log"].push_back({{"label", l.label}, {"text", l.text}});
        std::printf("%s\n", out.dump().c_str());
        return kExitOk;
    }
    for (const chart::LogEntry& l : runtime.log())
        std::printf("log: %s%s%s\n", l.label.c_str(), l.label.empty() ? "" : ": ", l.text.c_str());
    for (const std::string& e : runtime.errors()) std::printf("error: %s\n", e.c_str());
    std::string states;
    for (const std::string& s : final) states += (states.empty() ? "" : " ") + s;
    std::printf("%s: %s at %lld ms: %s\n", c.name().c_str(),
                runtime.finished(session) ? "finished" : "waiting",
                static_cast<long long>(runtime.now()), states.c_str());
    return kExitOk;
}

}  // namespace

int commandChart(int argc, char** argv) {
    ArgParser args("marq chart",
                   "SCXML state charts (the hotspot engine): validate one, or run one on a\n"
                   "virtual clock with scripted events, without a game server or device.");
    args.command("check", "validate a chart: exit 0, or 2 with file:line errors on stderr");
    args.command("run", "run a chart: FILE [--event NAME[:JSON]]... [--json]");
    if (!args.parse(argc, argv)) return kExitOk;
    if (args.command() == "check") return chartCheck(args.commandArgc(), args.commandArgv());
    return chartRun(args.commandArgc(), args.commandArgv());
}

}  // namespace marq::app
