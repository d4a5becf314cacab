#include "marq/game/layout.h"

#include <algorithm>
#include <cctype>

namespace marq::game {

bool isGameId(std::string_view id) {
    return !id.empty() && id.size() <= 64 && std::all_of(id.begin(), id.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
    });
}

namespace {
std::string quoted(std::string_view id) { return "'" + std::string(id) + "'"; }
}  // namespace

std::string playTeamXPath(std::string_view team) {
    return std::string(kPlayXPath) + "/Team[@id=" + quoted(team) + "]";
}

std::string instanceXPath(std::string_view team, std::string_view hotspot) {
    return playTeamXPath(team) + "/Hotspot[@id=" + quoted(hotspot) + "]";
}

std::string controllerXPath(std::string_view controller) {
    return std::string(kPlayXPath) + "/Controller[@id=" + quoted(controller) + "]";
}

std::string inventoryXPath(std::string_view team) { return playTeamXPath(team) + "/Inventory"; }

std::string markerXPath(std::string_view team, std::string_view marker) {
    return playTeamXPath(team) + "/Markers/Marker[@id=" + quoted(marker) + "]";
}

std::string valueXPath(std::string_view name) {
    return "/Game/Values/Value[@name=" + quoted(name) + "]";
}

std::string instanceKey(std::string_view team, std::string_view hotspot) {
    return std::string(team) + "/" + std::string(hotspot);
}

}  // namespace marq::game
