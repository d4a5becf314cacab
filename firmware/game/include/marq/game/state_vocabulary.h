#pragma once
/// \file
/// The thesis' vocabulary (marq/chart/vocabulary.h) on the shared state, as
/// the Sphinx server did it (thesis 6.2.1): CLIENT_ commands are written
/// into the instance's <Commands>, which the team's device watches; DB_
/// commands change the team's inventory, the hotspots' states and the
/// game's values; DB_ guards read them (layout.h has the places).
///
/// Commands are not applied at once: they are collected while a macrostep
/// runs and saved in the same batch as the instance's snapshot, so a
/// macrostep's effects and its new state are one unit (none is done twice
/// after a crash). Guards read the state as the last batch left it.
///
/// Thread safety: none (the server's loop).

#include <string>
#include <vector>

#include "marq/chart/vocabulary.h"
#include "marq/game/game_config.h"
#include "marq/game/game_state.h"
#include "marq/net/operation.h"

namespace marq::game {

class StateVocabulary final : public chart::Vocabulary {
public:
    /// Both must outlive it.
    StateVocabulary(GameState& state, const GameConfig& config);

    /// The macrostep about to run: instance `key` ("TEAM/HOTSPOT" or
    /// "venue/ID") at `step` (its saved step count; commands are numbered
    /// "STEP.N" after it).
    void begin(const std::string& key, std::uint64_t step);
    /// The operations the macrostep's commands made, in call order.
    std::vector<net::Operation> takeOperations();

    void command(const chart::Call& call) override;
    bool guard(const chart::Call& call) override;

private:
    struct Scope {
        std::string team;  ///< empty for a venue controller
        std::string hotspot;
        std::string xpath;
    };
    Scope scopeOf(const chart::Call& call) const;
    std::string argument(const chart::Call& call, const std::string& name, bool required) const;
    std::string idArgument(const chart::Call& call, const std::string& name) const;
    std::vector<std::string> values(const std::string& xpath);
    void valueSet(const chart::Call& call);

    GameState& state_;
    const GameConfig& config_;
    std::string key_;
    std::uint64_t step_ = 0;
    int commandsThisStep_ = 0;
    std::vector<net::Operation> ops_;
    std::vector<std::string> valuesAddedThisStep_;
};

}  // namespace marq::game
