#pragma once
// marq-gamed's configuration (docs/marq-gamed.md lists every key): where the
// charts are, its session on the state server, and the `dds:` section
// marq-stated and `marq state` read.

#include <chrono>
#include <filesystem>
#include <string>

#include "marq/net/state_transport.h"

namespace marq::gamed {

struct GamedConfig {
    std::filesystem::path file;
    /// Where <Chart src> files are found.
    std::filesystem::path charts = "/etc/marq/hotspots";
    /// The prefix of its session name on the server (each start is a new
    /// session, PREFIX-PID-RANDOM); empty: "<hostname>-gamed".
    std::string session;
    /// The interest group devices write their inbox events in (the server's
    /// watches see changes of their own group only).
    std::string group = "game";
    /// A blocking request gives up after this; the daemon then exits (1) and
    /// systemd restarts it, to resume from the state.
    std::chrono::milliseconds timeout{5000};
    /// How long start-up waits for the state server.
    std::chrono::milliseconds startWait{30000};
    net::TransportConfig transport;
};

/// Throws marq::Error with FILE:LINE for anything it cannot use.
GamedConfig loadGamedConfig(const std::filesystem::path& file);

}  // namespace marq::gamed
