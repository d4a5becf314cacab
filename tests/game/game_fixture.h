#pragma once
// A game of one team ("red") and one hotspot ("belt") on a local state, for
// the tests of the vocabulary's charts and of the server.

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "marq/game/game_server.h"
#include "marq/game/layout.h"

namespace marq::game::testing {

inline net::Operation operation(net::OpKind kind, std::string xpath, std::string value = {}) {
    net::Operation o;
    o.kind = kind;
    o.xpath = std::move(xpath);
    o.value = std::move(value);
    return o;
}

/// <Game> with the given charts (id -> src), hotspots (id -> chart), teams.
inline std::string gameXml(const std::vector<std::pair<std::string, std::string>>& charts,
                           const std::vector<std::pair<std::string, std::string>>& hotspots,
                           const std::vector<std::string>& teams, int capacity = 6,
                           const std::string& extra = {}) {
    std::string xml = "<Game name=\"test\"><Charts>";
    for (const auto& [id, src] : charts) xml += "<Chart id=\"" + id + "\" src=\"" + src + "\"/>";
    xml += "</Charts><Hotspots>";
    for (const auto& [id, chart] : hotspots)
        xml += "<Hotspot id=\"" + id + "\" chart=\"" + chart + "\"/>";
    xml += "</Hotspots><Teams>";
    for (const std::string& t : teams)
        xml += "<Team id=\"" + t + "\" capacity=\"" + std::to_string(capacity) +
               "\"><Player id=\"" + t + "-1\"/></Team>";
    return xml + "</Teams>" + extra + "</Game>";
}

inline void configure(GameState& state, const std::string& xml) {
    const net::Operation add = operation(net::OpKind::AddElement, "/", xml);
    ASSERT_TRUE(state.change(std::span<const net::Operation>(&add, 1)).ok());
}

inline std::vector<std::string> values(GameState& state, const std::string& xpath) {
    const net::Result r = state.query(operation(net::OpKind::GetAttribute, xpath));
    return r.ok() ? r.values : std::vector<std::string>{};
}

inline void change(GameState& state, net::Operation op) {
    const net::BatchResult r = state.change(std::span<const net::Operation>(&op, 1));
    ASSERT_TRUE(r.ok()) << op.xpath << ": " << r.results.back().message;
}

/// One hotspot chart of services/game/hotspots, played by team red.
class OneHotspot {
public:
    explicit OneHotspot(const std::string& src, int capacity = 6) {
        configure(state, gameXml({{"c", src}}, {{"belt", "c"}}, {"red"}, capacity));
        server = std::make_unique<GameServer>(
            state, ServerOptions{MARQ_HOTSPOT_DIR, [this] { return now; }});
        server->load();
        server->turn();
    }
    void post(const std::string& name, chart::Json data = chart::Json()) {
        chart::Event e;
        e.name = name;
        e.data = std::move(data);
        ASSERT_TRUE(server->post("red/belt", e).ok());
        server->turn();
    }
    /// "NAME ARGS" of each command written for the device, in order.
    std::vector<std::string> commands() {
        const std::string at = instanceXPath("red", "belt") + "/Commands/Command";
        const std::vector<std::string> names = values(state, at + "/@name");
        const std::vector<std::string> args = values(state, at + "/@args");
        std::vector<std::string> out;
        for (std::size_t i = 0; i < names.size() && i < args.size(); ++i)
            out.push_back(names[i] + " " + args[i]);
        return out;
    }
    std::vector<std::string> configuration() { return server->configuration("red/belt"); }
    bool finished() { return server->finished("red/belt"); }

    LocalGameState state;
    std::int64_t now = 1'000'000;
    std::unique_ptr<GameServer> server;
};

}  // namespace marq::game::testing
