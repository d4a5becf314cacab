// <Game> as the operator wrote it, checked before anything runs.

#include "marq/game/game_config.h"

#include <pugixml.hpp>
#include <set>

#include "marq/base/error.h"
#include "marq/game/layout.h"

namespace marq::game {

const GameConfig::Team* GameConfig::team(const std::string& id) const {
    for (const Team& t : teams)
        if (t.id == id) return &t;
    return nullptr;
}

bool GameConfig::hasHotspot(const std::string& id) const {
    for (const Hotspot& h : hotspots)
        if (h.id == id) return true;
    return false;
}

namespace {

std::string idOf(const pugi::xml_node& node, const char* attribute, const std::string& origin) {
    std::string id = node.attribute(attribute).value();
    if (!isGameId(id))
        throw Error(origin + ": <" + node.name() + " " + attribute + "=\"" + id +
                    "\">: not a name (letters, digits, '_', '-', '.'; at most 64)");
    return id;
}

void unique(std::set<std::string>& seen, const std::string& id, const pugi::xml_node& node,
            const std::string& origin) {
    if (!seen.insert(id).second)
        throw Error(origin + ": duplicate <" + std::string(node.name()) + " id=\"" + id + "\">");
}

}  // namespace

GameConfig parseGameConfig(const std::string& gameXml, const std::string& origin) {
    pugi::xml_document doc;
    if (!doc.load_string(gameXml.c_str()))
        throw Error(origin + ": the game is not well-formed XML");
    const pugi::xml_node game = doc.child("Game");
    if (!game) throw Error(origin + ": no <Game>");
    GameConfig config;
    config.name = game.attribute("name").value();
    std::set<std::string> charts, hotspots, teams, controllers;
    for (const pugi::xml_node& c : game.child("Charts").children("Chart")) {
        GameConfig::Chart chart{idOf(c, "id", origin), c.attribute("src").value()};
        unique(charts, chart.id, c, origin);
        if (chart.src.empty()) throw Error(origin + ": <Chart id=\"" + chart.id + "\"> has no src");
        config.charts.push_back(std::move(chart));
    }
    const auto knownChart = [&](const pugi::xml_node& node) {
        std::string chart = idOf(node, "chart", origin);
        if (!charts.count(chart))
            throw Error(origin + ": <" + std::string(node.name()) + " id=\"" +
                        node.attribute("id").value() + "\"> names chart '" + chart +
                        "', which <Charts> does not have");
        return chart;
    };
    for (const pugi::xml_node& h : game.child("Hotspots").children("Hotspot")) {
        // Hotspots without a chart are the exhibit controller's (docs/exhibit.md).
        if (!h.attribute("chart")) continue;
        GameConfig::Hotspot hotspot{idOf(h, "id", origin), knownChart(h)};
        unique(hotspots, hotspot.id, h, origin);
        config.hotspots.push_back(std::move(hotspot));
    }
    for (const pugi::xml_node& t : game.child("Teams").children("Team")) {
        GameConfig::Team team;
        team.id = idOf(t, "id", origin);
        if (team.id == kVenueTeam)
            throw Error(origin + ": <Team id=\"venue\">: the name is the venue controllers'");
        unique(teams, team.id, t, origin);
        if (t.attribute("capacity")) team.capacity = t.attribute("capacity").as_int(-1);
        if (team.capacity < 0)
            throw Error(origin + ": <Team id=\"" + team.id + "\"> has a bad capacity '" +
                        t.attribute("capacity").value() + "'");
        for (const pugi::xml_node& p : t.children("Player"))
            team.players.push_back(idOf(p, "id", origin));
        config.teams.push_back(std::move(team));
    }
    for (const pugi::xml_node& c : game.child("Controllers").children("Controller")) {
        GameConfig::Controller controller{idOf(c, "id", origin), knownChart(c),
                                          c.attribute("watch").value()};
        unique(controllers, controller.id, c, origin);
        config.controllers.push_back(std::move(controller));
    }
    return config;
}

}  // namespace marq::game
