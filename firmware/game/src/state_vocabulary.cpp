// The vocabulary's words as operations on the shared state (layout.h).

#include "marq/game/state_vocabulary.h"

#include <algorithm>

#include "marq/game/layout.h"
#include "state_operations.h"

namespace marq::game {

using chart::ExecutionError;
using net::Operation;
using net::OpKind;

namespace {

/// A JSON argument as the state holds it: strings as they are, the rest as
/// JSON text.
std::string text(const chart::Json& value) {
    return value.is_string() ? value.get<std::string>() : value.dump();
}

}  // namespace

StateVocabulary::StateVocabulary(GameState& state, const GameConfig& config)
    : state_(state), config_(config) {}

void StateVocabulary::begin(const std::string& key, std::uint64_t step) {
    key_ = key;
    step_ = step;
    commandsThisStep_ = 0;
    ops_.clear();
    valuesAddedThisStep_.clear();
}

std::vector<Operation> StateVocabulary::takeOperations() {
    std::vector<Operation> ops = std::move(ops_);
    ops_.clear();
    return ops;
}

StateVocabulary::Scope StateVocabulary::scopeOf(const chart::Call& call) const {
    if (call.session != key_)
        throw ExecutionError(call.where.text() + ": " + call.word.name + " from '" + call.session +
                             "' outside its macrostep");
    const auto slash = key_.find('/');
    Scope scope;
    const std::string team = key_.substr(0, slash);
    scope.hotspot = key_.substr(slash + 1);
    if (team == kVenueTeam) {
        scope.xpath = controllerXPath(scope.hotspot);
    } else {
        scope.team = team;
        scope.xpath = instanceXPath(team, scope.hotspot);
    }
    return scope;
}

std::string StateVocabulary::argument(const chart::Call& call, const std::string& name,
                                      bool required) const {
    if (call.args.contains(name)) return text(call.args[name]);
    if (required)
        throw ExecutionError(call.where.text() + ": " + call.word.name + " needs '" + name + "'");
    return {};
}

std::string StateVocabulary::idArgument(const chart::Call& call, const std::string& name) const {
    std::string id = argument(call, name, true);
    if (!isGameId(id))
        throw ExecutionError(call.where.text() + ": " + call.word.name + ": '" + id +
                             "' is not a name (letters, digits, '_', '-', '.')");
    return id;
}

std::vector<std::string> StateVocabulary::values(const std::string& xpath) {
    Operation q = detail::operation(OpKind::GetAttribute, xpath);
    net::Result r = state_.query(q);
    if (r.status == net::Status::NoMatch) return {};
    if (!r.ok()) throw ExecutionError("the shared state refused '" + xpath + "': " + r.message);
    return r.values;
}

void StateVocabulary::command(const chart::Call& call) {
    const Scope scope = scopeOf(call);
    const std::string& name = call.word.name;
    if (name.rfind("CLIENT_", 0) == 0) {
        const std::string seq = std::to_string(step_) + "." + std::to_string(++commandsThisStep_);
        ops_.push_back(detail::operation(OpKind::AddElement, scope.xpath + "/Commands",
                                         "<Command seq=\"" + seq + "\" name=\"" + name +
                                             "\" args=\"" + detail::xmlAttribute(call.args.dump()) +
                                             "\"/>"));
        return;
    }
    if (name == "DB_InventoryStore") {
        if (scope.team.empty())
            throw ExecutionError(call.where.text() + ": " + name +
                                 ": a venue controller has no inventory");
        ops_.push_back(detail::operation(OpKind::AddElement, inventoryXPath(scope.team),
                                         "<Item id=\"" + idArgument(call, "item") + "\"/>"));
    } else if (name == "DB_CloseContext") {
        std::string context =
            call.args.contains("context") ? idArgument(call, "context") : scope.hotspot;
        if (!config_.hasHotspot(context))
            throw ExecutionError(call.where.text() + ": " + name + ": no hotspot '" + context +
                                 "'");
        // From a team's instance: closed for that team; from a venue
        // controller: for every team.
        const std::string teams =
            scope.team.empty() ? std::string(kPlayXPath) + "/Team" : playTeamXPath(scope.team);
        Operation update = detail::operation(
            OpKind::UpdateAttribute, teams + "/Hotspot[@id='" + context + "']/@state", "closed");
        ops_.push_back(std::move(update));
    } else if (name == "DB_ValueSet") {
        valueSet(call);
    } else {
        throw ExecutionError(call.where.text() + ": " + name + " is not a command");
    }
}

void StateVocabulary::valueSet(const chart::Call& call) {
    const std::string name = idArgument(call, "name");
    const std::string value = argument(call, "value", false);
    const bool exists = std::find(valuesAddedThisStep_.begin(), valuesAddedThisStep_.end(), name) !=
                            valuesAddedThisStep_.end() ||
                        !values(valueXPath(name) + "/@value").empty();
    if (exists) {
        ops_.push_back(
            detail::operation(OpKind::UpdateAttribute, valueXPath(name) + "/@value", value));
        return;
    }
    valuesAddedThisStep_.push_back(name);
    ops_.push_back(detail::operation(
        OpKind::AddElement, "/Game/Values",
        "<Value name=\"" + name + "\" value=\"" + detail::xmlAttribute(value) + "\"/>"));
}

bool StateVocabulary::guard(const chart::Call& call) {
    const Scope scope = scopeOf(call);
    const std::string& name = call.word.name;
    if (name == "DB_ValueIs") {
        const std::vector<std::string> v = values(valueXPath(idArgument(call, "name")) + "/@value");
        return !v.empty() && v.front() == argument(call, "value", false);
    }
    if (scope.team.empty())
        throw ExecutionError(call.where.text() + ": " + name +
                             ": a venue controller has no team (only DB_ValueIs)");
    if (name == "DB_PlayerRegistered") {
        const std::vector<std::string> v = values(scope.xpath + "/@player");
        return !v.empty() && !v.front().empty();
    }
    if (name == "DB_InventoryIs")
        return !values(inventoryXPath(scope.team) + "/Item[@id='" + idArgument(call, "item") +
                       "']/@id")
                    .empty();
    if (name == "DB_InventoryFull" || name == "DB_InventoryNotFull") {
        const GameConfig::Team* team = config_.team(scope.team);
        const std::size_t held = values(inventoryXPath(scope.team) + "/Item/@id").size();
        const bool full = team && held >= static_cast<std::size_t>(team->capacity);
        return name == "DB_InventoryFull" ? full : !full;
    }
    if (name == "DB_MarkerVisible" || name == "DB_MarkerNotVisible") {
        const std::vector<std::string> v =
            values(markerXPath(scope.team, idArgument(call, "marker")) + "/@visible");
        const bool visible = !v.empty() && v.front() == "true";
        return name == "DB_MarkerVisible" ? visible : !visible;
    }
    throw ExecutionError(call.where.text() + ": " + name + " is not a DB_ guard");
}

}  // namespace marq::game
