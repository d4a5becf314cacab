// The venue around the console in its browser test (console.test.mjs): the
// parts that need a venue identity of their own, one process each (DDS
// takes one security configuration per domain and process).
//
//   console_test_venue exhibits CONFIG DIR   exhibit controllers' logic on the state
//                                            server (morse and enigma switched on,
//                                            vault off), as marq-exhibitd runs it; each
//                                            output the controller hands out is printed
//                                            as a JSON line (the host has no GPIO the
//                                            test can drive: the emulated board does)
//   console_test_venue device CONFIG NAME    a device's heartbeat and markers at 10 Hz
//                                            until a "stop" line on stdin
//
// Both print {"ready":true} once running and end at "quit" or end of input.

#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "exhibit_controller.h"
#include "marq/net/state_transport.h"
#include "marq/net/telemetry.h"
#include "network_game_state.h"

namespace {

using namespace marq;
using std::chrono::milliseconds;

/// A line from stdin if one is there within `wait`; "quit" at end of input.
std::string lineWithin(milliseconds wait) {
    pollfd p{STDIN_FILENO, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(wait.count())) <= 0) return {};
    std::string line;
    if (!std::getline(std::cin, line)) return "quit";
    return line;
}

void say(const nlohmann::json& j) { std::cout << j.dump() << std::endl; }

int exhibits(const net::TransportConfig& transport, const std::string& dir) {
    exhibit::NetworkOptions options;
    options.device = "exhibit";
    options.group = "exhibits";
    options.timeout = milliseconds(5000);
    exhibit::NetworkGameState state(transport, options, dir);
    if (!state.waitForServer(milliseconds(20000)).connected) {
        std::cerr << "console_test_venue: no state server in 20 s\n";
        return 1;
    }
    exhibit::ExhibitController controller(
        {{"morse", "Morse station", "exhibit1_switch", "exhibit1_mode", {"free"}},
         {"enigma", "Enigma", "exhibit2_switch", "exhibit2_mode", {"free"}},
         {"vault", "Vault door", "exhibit3_switch", "exhibit3_mode", {"free"}}},
        state);
    const std::map<std::string, bool> switches{{"morse", true}, {"enigma", true}, {"vault", false}};
    controller.start(switches);
    auto handOut = [&] {
        const auto outputs = controller.pendingOutputs();
        for (const auto& o : outputs)
            say({{"exhibit", o.exhibit},
                 {"line", o.line},
                 {"active", o.active},
                 {"cause", o.cause}});
        controller.recordOutputs(outputs);  // as marq-exhibitd does after driving the lines
    };
    handOut();
    say({{"ready", true}});
    for (;;) {
        const std::string line = lineWithin(milliseconds(20));
        if (line == "quit") return 0;
        // The daemon's loop: the network, then the outputs it implies.
        const exhibit::NetworkEvents events = state.poll();
        if (events.connected) controller.start(switches, "reconciled");
        if (events.remoteChange || events.connected) handOut();
    }
}

int device(const net::TransportConfig& transport, const std::string& name) {
    net::TelemetryPublisher telemetry(transport, name, {"kiosk", "raspberry-pi-4", "0.1.0-test"});
    telemetry.lastError("the visible-marker update refused: NoMatch");
    say({{"ready", true}});
    std::uint32_t frame = 0;
    const std::int32_t markers[] = {3, 17};
    bool beating = true;
    for (;;) {
        const std::string line = lineWithin(milliseconds(100));
        if (line == "quit") return 0;
        if (line == "stop") {
            beating = false;
            say({{"stopped", true}});
        }
        if (!beating) continue;
        frame += 3;
        telemetry.heartbeat(frame, 29.5F, 2, "tracking");
        telemetry.markers(markers);
    }
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 4) {
        std::cerr << "usage: console_test_venue exhibits CONFIG DIR | device CONFIG NAME\n";
        return 2;
    }
    try {
        const std::string mode = argv[1];
        const net::TransportConfig transport = net::loadTransportConfig(argv[2]);
        if (mode == "exhibits") return exhibits(transport, argv[3]);
        if (mode == "device") return device(transport, argv[3]);
        std::cerr << "console_test_venue: unknown mode '" << mode << "'\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "console_test_venue: " << e.what() << "\n";
        return 1;
    }
}
