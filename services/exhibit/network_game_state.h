#pragma once
// The exhibit controller's game state on the museum's state server
// (marq-stated over DDS, net::StateClient), with the local, journaled store
// as its mirror and offline fallback (docs/exhibit.md, "On the state
// server").
//
// - While the server is reachable, a change is applied on the server first
//   (blocking: durable there when change() returns) and then to the mirror;
//   queries read the mirror, so the controller's many small reads never wait
//   for the network.
// - The mirror follows the server through one asynchronous watch on
//   /Game/Exhibits and /Game/Hotspots: a mode the game commands on the
//   server reaches the mirror in poll(), and the controller's
//   pendingOutputs() drives the outputs from it.
// - While the server is unreachable, changes go to the mirror only: the
//   controller works from its last known state. On (re)connection the mirror
//   is replaced by the server's state and the controller reconciles the
//   server with its switches (the switches are the physical truth; modes are
//   the game's, so a mode set locally while offline is superseded).
//
// Thread safety: none (one thread owns it, the DDS callbacks run in poll()).

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "exhibit_controller.h"
#include "local_game_state.h"
#include "marq/net/state_client.h"
#include "marq/net/state_transport.h"

namespace marq::exhibit {

struct NetworkOptions {
    /// The session name on the server; empty: "<hostname>-exhibit".
    std::string device;
    /// The interest group (DDS partition): the game's mode commands must be
    /// made in it for the watch to report them.
    std::string group = "exhibits";
    /// A blocking change gives up after this and the controller goes offline.
    std::chrono::milliseconds timeout{3000};
};

/// What poll() saw.
struct NetworkEvents {
    /// The server became reachable (first time or again): reconcile now.
    bool connected = false;
    /// The server went away: working from the last known state.
    bool disconnected = false;
    /// The mirror took changes made on the server by someone else.
    bool remoteChange = false;
    /// One line per exhibit or hotspot that changed remotely, for the log.
    std::vector<std::string> changes;
};

class NetworkGameState final : public GameStatePort {
public:
    /// `localDirectory`: the mirror's journal and snapshots (empty: memory).
    NetworkGameState(const net::TransportConfig& transport, NetworkOptions options,
                     const std::filesystem::path& localDirectory);
    ~NetworkGameState() override;
    NetworkGameState(const NetworkGameState&) = delete;
    NetworkGameState& operator=(const NetworkGameState&) = delete;

    net::BatchResult change(std::span<const net::Operation> ops) override;
    net::Result query(const net::Operation& op) override;

    /// Takes what arrived from the network (never blocks for long: a
    /// (re)connection fetches the server's state once, blocking up to the
    /// timeout). Call it from the controller's loop.
    NetworkEvents poll();
    /// Waits up to `timeout` for a server, then poll()s (start-up).
    NetworkEvents waitForServer(std::chrono::milliseconds timeout);

    bool online() const { return online_; }
    std::string xml() const { return local_.xml(); }
    const net::RecoveryReport& recovery() const { return local_.recovery(); }
    const std::string& session() const;

private:
    bool connect(NetworkEvents& events);
    bool replaceMirror(const std::vector<std::string>& serverParts, NetworkEvents& events);
    void goOffline(const std::string& why, NetworkEvents& events);

    NetworkOptions options_;
    LocalGameState local_;
    std::shared_ptr<net::StateConnection> connection_;
    std::unique_ptr<net::StateClient> client_;
    bool online_ = false;
    bool watching_ = false;
    /// The watch fired: fetch the state (in order with our own changes).
    bool refreshWanted_ = false;
    net::StateClient::Ticket fetchTicket_ = 0;
    /// The newest request whose reply carried the server's state.
    net::StateClient::Ticket lastOrderedTicket_ = 0;
    std::chrono::steady_clock::time_point nextAttempt_{};
};

/// What the server watch covers: the exhibits and their hotspots.
inline constexpr const char* kExhibitStateXPath = "/Game/Exhibits | /Game/Hotspots";

}  // namespace marq::exhibit
