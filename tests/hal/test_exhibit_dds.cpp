// The exhibit controller on the museum's state server: real DDS traffic on
// loopback between the controller (in this process), a real marq-stated
// (a child process) and a second, independent client playing the game.
// Switch changes are fed through the controller's input API, as the GPIO
// loop of marq-exhibitd does (GPIO itself is tested on the emulated board).

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>

#include "exhibit_controller.h"
#include "marq/net/security_provisioning.h"
#include "marq/net/state_client.h"
#include "net/dds_test_util.h"
#include "network_game_state.h"

namespace marq::exhibit {
namespace {

using net::test::eventually;
using net::test::loopbackTransport;
using net::test::ScratchDir;
using net::test::ServerProcess;
using std::chrono::milliseconds;

std::vector<ExhibitSpec> twoExhibits() {
    ExhibitSpec morse{
        "morse", "Morse station", "exhibit1_switch", "exhibit1_mode", {"free", "input"}};
    ExhibitSpec enigma{"enigma", "Enigma", "exhibit2_switch", "exhibit2_mode", {"free"}};
    return {morse, enigma};
}

NetworkOptions exhibitOptions() {
    NetworkOptions o;
    o.device = "hall2-exhibit";
    o.group = "exhibits";
    o.timeout = milliseconds(5000);
    return o;
}

net::ClientOptions gameOptions() {
    net::ClientOptions o;
    o.session = "game-master";
    o.group = "exhibits";
    o.timeout = milliseconds(8000);
    return o;
}

std::string gameAttribute(net::StateClient& game, const std::string& xpath) {
    const net::Result r = game.getAttribute(xpath);
    return r.ok() && !r.values.empty() ? r.values.front()
                                       : "<" + std::string(statusName(r.status)) + ">";
}

bool gameSeesExhibit(net::StateClient& game, const std::string& id) {
    const net::Result r = game.getElementExists(exhibitXPath(id));
    return r.ok() && r.values == std::vector<std::string>{"true"};
}

const OutputCommand* outputFor(const std::vector<OutputCommand>& outs, const std::string& id) {
    for (const auto& o : outs)
        if (o.exhibit == id) return &o;
    return nullptr;
}

std::string securityYaml(const net::SecurityConfig& s) {
    return "  security:\n    identity_ca: " + s.identityCa.string() +
           "\n    certificate: " + s.certificate.string() +
           "\n    private_key: " + s.privateKey.string() +
           "\n    permissions_ca: " + s.permissionsCa.string() +
           "\n    governance: " + s.governance.string() +
           "\n    permissions: " + s.permissions.string() + "\n";
}

// The game is another device with its own venue identity: `marq state`
// processes (DDS allows one configuration per domain and process).
class GameCli {
public:
    GameCli(const std::filesystem::path& dir, const net::SecurityConfig& identity) {
        config_ = dir / "game.yaml";
        std::ofstream(config_) << "dds:\n  domain: " << net::test::testDomain()
                               << "\n  peers: [127.0.0.1]\n  interfaces: [lo]\n  lease_ms: 1000\n"
                                  "  max_participants: 12\n"
                               << securityYaml(identity);
    }
    std::vector<std::string> args(std::vector<std::string> command) const {
        std::vector<std::string> all{MARQ_BINARY,      "state",   "--config",
                                     config_.string(), "--group", "exhibits",
                                     "--timeout",      "15000",   "--json"};
        all.insert(all.end(), command.begin(), command.end());
        return all;
    }
    marq::testing::ProgramResult run(std::vector<std::string> command) const {
        return marq::testing::runProgram(args(std::move(command)));
    }

private:
    std::filesystem::path config_;
};

TEST(ExhibitOnStateServer, SwitchesReachTheGameAndItsCommandsDriveTheOutputs) {
    MARQ_SKIP_DDS_UNDER_EMULATOR();
    const ScratchDir dir;
    const auto venue = dir.path() / "venue";
    net::ProvisionOptions provisioning;
    provisioning.directory = venue;
    provisioning.devices = {"server", "exhibit", "game"};
    net::provisionVenue(provisioning);
    ServerProcess server(dir.path() / "state", net::test::testDomain(),
                         securityYaml(net::provisionedSecurity(venue, "server")));
    server.start();

    net::TransportConfig exhibitTransport = loopbackTransport();
    exhibitTransport.security = net::provisionedSecurity(venue, "exhibit");
    NetworkGameState port(exhibitTransport, exhibitOptions(), dir.path() / "mirror");
    ASSERT_TRUE(port.waitForServer(milliseconds(15000)).connected) << "no state server in 15 s";
    ExhibitController controller(twoExhibits(), port);
    controller.start({{"morse", true}, {"enigma", true}});
    auto outs = controller.pendingOutputs();
    ASSERT_EQ(outs.size(), 2u);
    EXPECT_FALSE(outputFor(outs, "enigma")->active);

    const GameCli game(dir.path(), net::provisionedSecurity(venue, "game"));
    auto ids = game.run({"get", "/Game/Exhibits/Exhibit/@id"});
    ASSERT_EQ(ids.exitCode, 0) << ids.err;
    EXPECT_NE(ids.out.find("\"morse\""), std::string::npos) << ids.out;
    EXPECT_NE(ids.out.find("\"enigma\""), std::string::npos) << ids.out;

    // The game watches morse's hotspot; a staff switch takes morse out.
    const std::string watchTag = "game-watch-" + std::to_string(::getpid());
    const pid_t watcher = marq::testing::startProgram(
        game.args({"watch", hotspotXPath("morse") + "/@state", "--count", "1"}), {}, watchTag);
    const std::string watcherErr = ::testing::TempDir() + "/" + watchTag + ".err";
    ASSERT_TRUE(eventually(
        [&] {
            port.poll();
            return marq::testing::slurp(watcherErr).find("watching") != std::string::npos;
        },
        milliseconds(15000)))
        << marq::testing::slurp(watcherErr);
    controller.switchChanged("morse", false, "switch exhibit1_switch (5 edges in 0.4 ms)");
    EXPECT_FALSE(controller.inGame("morse"));
    const auto watched = marq::testing::waitProgram(watcher, watchTag);
    ASSERT_EQ(watched.exitCode, 0) << watched.err;
    EXPECT_NE(watched.out.find("\"values\":[\"closed\"]"), std::string::npos) << watched.out;
    const auto exists = game.run({"get", exhibitXPath("morse")});
    EXPECT_EQ(exists.exitCode, 1) << "a switched-off exhibit leaves the game: " << exists.out;
    const auto stateBy = game.run({"get", hotspotXPath("morse") + "/@stateBy"});
    EXPECT_NE(stateBy.out.find("switch exhibit1_switch (5 edges in 0.4 ms)"), std::string::npos)
        << stateBy.out;

    // The game commands enigma's special mode: the controller's watch brings
    // it to the mirror and the mode output goes active, with the cause.
    ASSERT_EQ(
        game.run({"set", exhibitXPath("enigma") + "/@modeBy", "command: game master"}).exitCode, 0);
    const auto set = game.run({"set", exhibitXPath("enigma") + "/@mode", "free"});
    ASSERT_EQ(set.exitCode, 0) << set.err;
    const auto applied = std::chrono::steady_clock::now();
    std::vector<std::string> remoteChanges;
    std::vector<OutputCommand> driven;
    ASSERT_TRUE(eventually([&] {
        const NetworkEvents events = port.poll();
        remoteChanges.insert(remoteChanges.end(), events.changes.begin(), events.changes.end());
        if (events.remoteChange) driven = controller.pendingOutputs();
        return !driven.empty();
    })) << "the command never reached the controller";
    const double latencyMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - applied)
            .count();
    ASSERT_EQ(driven.size(), 1u);
    EXPECT_EQ(driven[0].exhibit, "enigma");
    EXPECT_EQ(driven[0].line, "exhibit2_mode");
    EXPECT_TRUE(driven[0].active);
    EXPECT_EQ(driven[0].cause, "mode free (command: game master)");
    std::string logged;
    for (const auto& line : remoteChanges) logged += line + "\n";
    EXPECT_NE(logged.find("exhibit enigma: mode normal (modeBy: switch exhibit2_switch (first "
                          "start)) -> mode free (modeBy: command: game master)"),
              std::string::npos)
        << "the change is logged with its cause:\n"
        << logged;
    std::printf("server-applied command to output: %.1f ms (DDS Security on)\n", latencyMs);

    // A command for the switched-off exhibit finds nothing to change.
    const auto refused = game.run({"set", exhibitXPath("morse") + "/@mode", "free"});
    EXPECT_EQ(refused.exitCode, 1);
    EXPECT_NE(refused.out.find("NoMatch"), std::string::npos) << refused.out;
    // Back to normal: the output follows.
    ASSERT_EQ(game.run({"set", exhibitXPath("enigma") + "/@mode", "normal"}).exitCode, 0);
    ASSERT_TRUE(eventually([&] {
        port.poll();
        driven = controller.pendingOutputs();
        return !driven.empty();
    }));
    EXPECT_FALSE(driven[0].active);
    EXPECT_EQ(server.stop(SIGTERM).exitCode, 0);
}

TEST(ExhibitOnStateServer, WorksOfflineAndReconcilesWhenTheServerComesBack) {
    MARQ_SKIP_DDS_UNDER_EMULATOR();
    const ScratchDir dir;
    ServerProcess server(dir.path() / "state");
    std::map<std::string, bool> switches{{"morse", true}, {"enigma", true}};
    {
        // No server at all: the controller starts from its own store.
        NetworkGameState port(loopbackTransport(), exhibitOptions(), dir.path() / "mirror");
        EXPECT_FALSE(port.waitForServer(milliseconds(300)).connected);
        EXPECT_FALSE(port.online());
        ExhibitController controller(twoExhibits(), port);
        controller.start(switches);
        controller.switchChanged("morse", false, "switch exhibit1_switch (offline)");
        switches["morse"] = false;
        EXPECT_FALSE(controller.inGame("morse"));
        EXPECT_EQ(controller.hotspotState("morse"), "closed");

        // The server appears: its state is mirrored and the switches pushed.
        server.start();
        ASSERT_TRUE(eventually(
            [&] {
                if (!port.poll().connected) return false;
                controller.start(switches, "reconciled with the state server");
                return true;
            },
            milliseconds(15000)));
        auto gameConnection = std::make_shared<net::StateConnection>(loopbackTransport());
        ASSERT_TRUE(gameConnection->waitForServer(milliseconds(10000)));
        net::StateClient game(gameConnection, gameOptions());
        EXPECT_FALSE(gameSeesExhibit(game, "morse"));
        EXPECT_TRUE(gameSeesExhibit(game, "enigma"));
        EXPECT_EQ(gameAttribute(game, hotspotXPath("morse") + "/@state"), "closed");
        // The server never had these hotspots: for it, this is the first start.
        EXPECT_EQ(gameAttribute(game, hotspotXPath("morse") + "/@stateBy"),
                  "switch exhibit1_switch (first start)");
        ASSERT_TRUE(game.updateAttribute(exhibitXPath("enigma") + "/@mode", "free").ok());
        ASSERT_TRUE(eventually([&] {
            port.poll();
            return controller.mode("enigma") == "free";
        }));

        // The server goes away: the last known state stays and a switch
        // still works; when it is back the server learns the switch.
        EXPECT_EQ(server.stop(SIGTERM).exitCode, 0);
        ASSERT_TRUE(eventually([&] { return port.poll().disconnected; }, milliseconds(10000)));
        EXPECT_EQ(controller.mode("enigma"), "free") << "the last known state is kept";
        controller.switchChanged("enigma", false, "switch exhibit2_switch (offline)");
        switches["enigma"] = false;
        EXPECT_FALSE(controller.inGame("enigma"));

        server.start();
        ASSERT_TRUE(eventually(
            [&] {
                if (!port.poll().connected) return false;
                controller.start(switches, "reconciled with the state server");
                return true;
            },
            milliseconds(15000)));
        ASSERT_TRUE(eventually([&] {
            gameConnection->poll();
            return !gameSeesExhibit(game, "enigma");
        }));
        EXPECT_EQ(gameAttribute(game, hotspotXPath("enigma") + "/@state"), "closed");
        EXPECT_EQ(gameAttribute(game, hotspotXPath("enigma") + "/@stateBy"),
                  "switch exhibit2_switch (reconciled with the state server)");
        server.stop(SIGTERM);
    }
    // Restarted without a server: the mirror on disk is the last known state.
    NetworkGameState again(loopbackTransport(), exhibitOptions(), dir.path() / "mirror");
    EXPECT_FALSE(again.online());
    ExhibitController controller(twoExhibits(), again);
    EXPECT_FALSE(controller.inGame("morse"));
    EXPECT_FALSE(controller.inGame("enigma"));
    EXPECT_EQ(controller.hotspotState("enigma"), "closed");
}

}  // namespace
}  // namespace marq::exhibit
