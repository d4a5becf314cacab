#include "exhibit_controller.h"

#include <algorithm>

#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/net/state_document.h"

namespace marq::exhibit {
namespace {

net::Operation op(net::OpKind kind, std::string xpath, std::string name = {},
                  std::string value = {}) {
    net::Operation o;
    o.kind = kind;
    o.xpath = std::move(xpath);
    o.name = std::move(name);
    o.value = std::move(value);
    return o;
}

}  // namespace

std::string exhibitXPath(const std::string& id) {
    return "/Game/Exhibits/Exhibit[@id='" + id + "']";
}
std::string hotspotXPath(const std::string& id) {
    return "/Game/Hotspots/Hotspot[@id='" + id + "']";
}

ExhibitController::ExhibitController(std::vector<ExhibitSpec> exhibits, GameStatePort& state)
    : exhibits_(std::move(exhibits)), state_(state) {
    for (const auto& e : exhibits_) {
        if (e.id.empty() || e.id.find('\'') != std::string::npos)
            throw Error("exhibit id '" + e.id + "' must be non-empty and without quotes");
        if (std::count_if(exhibits_.begin(), exhibits_.end(),
                          [&](const ExhibitSpec& o) { return o.id == e.id; }) > 1)
            throw Error("exhibit '" + e.id + "' is configured twice");
    }
}

const ExhibitSpec* ExhibitController::find(const std::string& id) const {
    for (const auto& e : exhibits_)
        if (e.id == id) return &e;
    return nullptr;
}

std::optional<std::string> ExhibitController::attribute(const std::string& xpath) {
    const net::Result r = state_.query(op(net::OpKind::GetAttribute, xpath));
    if (!r.ok() || r.values.empty()) return std::nullopt;
    return r.values.front();
}

void ExhibitController::apply(const std::vector<net::Operation>& ops, const std::string& what) {
    if (ops.empty()) return;
    const net::BatchResult r = state_.change(ops);
    if (!r.ok()) {
        const std::string message =
            r.results.empty() ? std::string(net::statusName(r.status)) : r.results.back().message;
        throw Error("game state: " + what + " failed at operation " +
                    std::to_string(r.failedIndex) + ": " + message);
    }
}

bool ExhibitController::inGame(const std::string& exhibitId) {
    const net::Result r = state_.query(op(net::OpKind::GetElementExists, exhibitXPath(exhibitId)));
    return r.ok() && !r.values.empty() && r.values.front() == "true";
}

std::string ExhibitController::mode(const std::string& exhibitId) {
    return attribute(exhibitXPath(exhibitId) + "/@mode").value_or("");
}

std::string ExhibitController::hotspotState(const std::string& exhibitId) {
    return attribute(hotspotXPath(exhibitId) + "/@state").value_or("");
}

std::vector<net::Operation> ExhibitController::switchOps(const ExhibitSpec& e, bool on,
                                                         const std::string& cause) {
    // Only what differs: an exhibit already in the game is not added twice,
    // and a hotspot someone is playing stays as the game set it.
    std::vector<net::Operation> ops;
    const bool present = inGame(e.id);
    const std::string hotspot = hotspotState(e.id);
    if (on && !present)
        ops.push_back(op(net::OpKind::AddElement, "/Game/Exhibits", {},
                         "<Exhibit id=\"" + net::xmlEscaped(e.id) + "\" name=\"" +
                             net::xmlEscaped(e.name) + "\" mode=\"normal\" modeBy=\"" +
                             net::xmlEscaped(cause) + "\"/>"));
    if (!on && present) ops.push_back(op(net::OpKind::RemoveElement, exhibitXPath(e.id)));
    if (on && hotspot == "closed")
        ops.push_back(op(net::OpKind::UpdateAttribute, hotspotXPath(e.id) + "/@state", {}, "free"));
    if (!on && hotspot != "closed")
        ops.push_back(
            op(net::OpKind::UpdateAttribute, hotspotXPath(e.id) + "/@state", {}, "closed"));
    if (!ops.empty())
        ops.push_back(
            op(net::OpKind::UpdateAttribute, hotspotXPath(e.id) + "/@stateBy", {}, cause));
    return ops;
}

void ExhibitController::start(const std::map<std::string, bool>& switchOn,
                              const std::string& occasion) {
    if (state_.query(op(net::OpKind::GetElementExists, "/Game")).values.front() != "true")
        apply({op(net::OpKind::AddElement, "/", {}, "<Game/>")}, "creating /Game");
    std::vector<net::Operation> skeleton;
    for (const char* part : {"Exhibits", "Hotspots"}) {
        if (state_.query(op(net::OpKind::GetElementExists, std::string("/Game/") + part))
                .values.front() != "true")
            skeleton.push_back(
                op(net::OpKind::AddElement, "/Game", {}, std::string("<") + part + "/>"));
    }
    apply(skeleton, "creating the exhibit and hotspot lists");
    for (const auto& e : exhibits_) {
        const bool firstStart =
            state_.query(op(net::OpKind::GetElementExists, hotspotXPath(e.id))).values.front() !=
            "true";
        if (firstStart)
            apply(
                {op(net::OpKind::AddElement, "/Game/Hotspots", {},
                    "<Hotspot id=\"" + net::xmlEscaped(e.id) + "\" state=\"free\" stateBy=\"\"/>")},
                "adding hotspot " + e.id);
        const auto it = switchOn.find(e.id);
        if (it == switchOn.end()) continue;
        const std::string cause =
            "switch " + e.switchLine + (firstStart ? " (first start)" : " (" + occasion + ")");
        const auto ops = switchOps(e, it->second, cause);
        if (ops.empty()) {
            MARQ_LOG(Notice) << "exhibit " << e.id << ": " << (it->second ? "on" : "off")
                             << (it->second ? ", mode " + mode(e.id) : std::string())
                             << " (last known state, switch " << e.switchLine << " agrees)";
            continue;
        }
        apply(ops, "reconciling exhibit " + e.id);
        MARQ_LOG(Notice) << "exhibit " << e.id << ": " << (it->second ? "on" : "off") << " by "
                         << cause
                         << (it->second ? ": back in the game, hotspot free"
                                        : ": removed from the game, hotspot closed");
    }
}

void ExhibitController::switchChanged(const std::string& exhibitId, bool on,
                                      const std::string& cause) {
    const ExhibitSpec* e = find(exhibitId);
    if (!e) throw Error("no exhibit '" + exhibitId + "'");
    const auto ops = switchOps(*e, on, cause);
    if (ops.empty()) return;  // e.g. a change that start() already took in
    apply(ops, "switching exhibit " + exhibitId);
    MARQ_LOG(Notice) << "exhibit " << exhibitId << ": " << (on ? "on" : "off") << " by " << cause
                     << (on ? ": back in the game, hotspot free"
                            : ": removed from the game, hotspot closed");
}

net::Result ExhibitController::command(const std::string& exhibitId, const std::string& newMode,
                                       const std::string& cause) {
    if (!find(exhibitId))
        return net::Result::failure(net::Status::InvalidArgument, "no exhibit '" + exhibitId + "'");
    if (!inGame(exhibitId))
        return net::Result::failure(net::Status::NoMatch,
                                    "exhibit '" + exhibitId + "' is switched off");
    const std::vector<net::Operation> ops{
        op(net::OpKind::UpdateAttribute, exhibitXPath(exhibitId) + "/@mode", {}, newMode),
        op(net::OpKind::UpdateAttribute, exhibitXPath(exhibitId) + "/@modeBy", {}, cause)};
    const net::BatchResult r = state_.change(ops);
    if (!r.ok()) return r.results.empty() ? net::Result::failure(r.status, "") : r.results.back();
    MARQ_LOG(Notice) << "exhibit " << exhibitId << ": mode " << newMode << " by " << cause;
    return net::Result{};
}

std::vector<OutputCommand> ExhibitController::pendingOutputs() {
    std::vector<OutputCommand> out;
    for (const auto& e : exhibits_) {
        if (e.modeLine.empty()) continue;
        const bool present = inGame(e.id);
        const std::string m = present ? mode(e.id) : "";
        const bool active = present && std::find(e.activeModes.begin(), e.activeModes.end(), m) !=
                                           e.activeModes.end();
        const auto it = applied_.find(e.id);
        if (it != applied_.end() && it->second == active) continue;
        std::string cause;
        if (!present)
            cause =
                "exhibit off (" + attribute(hotspotXPath(e.id) + "/@stateBy").value_or("") + ")";
        else
            cause =
                "mode " + m + " (" + attribute(exhibitXPath(e.id) + "/@modeBy").value_or("") + ")";
        applied_[e.id] = active;
        out.push_back({e.id, e.modeLine, active, cause});
    }
    return out;
}

void ExhibitController::recordOutputs(const std::vector<OutputCommand>& driven) {
    std::vector<net::Operation> ops;
    for (const auto& o : driven) {
        const std::string level = o.active ? "active" : "inactive";
        const std::string hotspot = hotspotXPath(o.exhibit);
        // A level the state already has is not written again: a restart
        // drives what was recorded, and rewriting it would journal (and
        // notify) a change that is none.
        if (const auto recorded = attribute(hotspot + "/@output")) {
            if (*recorded != level)
                ops.push_back(op(net::OpKind::UpdateAttribute, hotspot + "/@output", {}, level));
        } else {
            ops.push_back(op(net::OpKind::AddAttribute, hotspot, "output", level));
        }
    }
    if (ops.empty()) return;
    const net::BatchResult r = state_.change(ops);
    if (!r.ok()) {
        MARQ_LOG(Warning) << "game state: recording the output levels failed at operation "
                          << r.failedIndex << ": "
                          << (r.results.empty() ? std::string(net::statusName(r.status))
                                                : r.results.back().message);
    }
}

std::string ExhibitController::summary() {
    std::string s;
    for (const auto& e : exhibits_) {
        if (!s.empty()) s += ", ";
        s += e.id + (inGame(e.id) ? " on (" + mode(e.id) + ")" : " off");
    }
    return s;
}

}  // namespace marq::exhibit
