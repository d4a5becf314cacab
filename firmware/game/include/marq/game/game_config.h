#pragma once
/// \file
/// A game as the operator configures it in the shared state (layout.h):
/// charts, hotspots, teams with their players, venue controllers.
///
/// Thread safety: plain data.

#include <string>
#include <vector>

namespace marq::game {

struct GameConfig {
    struct Chart {
        std::string id;
        std::string src;  ///< relative to the server's chart folder
    };
    struct Hotspot {
        std::string id;
        std::string chart;
    };
    struct Team {
        std::string id;
        /// Items the inventory holds before DB_InventoryFull() (the thesis'
        /// handheld showed six slots).
        int capacity = 6;
        std::vector<std::string> players;
    };
    /// A chart bound to no team or hotspot (the thesis' Muddleware
    /// controller, 5.5): it gets `state.changed` whenever what `watch`
    /// selects changes.
    struct Controller {
        std::string id;
        std::string chart;
        std::string watch;  ///< an XPath; empty: no events from the state
    };
    std::string name;
    std::vector<Chart> charts;
    std::vector<Hotspot> hotspots;
    std::vector<Team> teams;
    std::vector<Controller> controllers;

    const Team* team(const std::string& id) const;
    bool hasHotspot(const std::string& id) const;
};

/// Reads <Game> (its XML as getElement returns it). Throws marq::Error
/// naming the element for a missing or bad id, an unknown chart, a
/// duplicate; `origin` names where the XML came from.
GameConfig parseGameConfig(const std::string& gameXml, const std::string& origin);

}  // namespace marq::game
