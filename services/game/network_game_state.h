#pragma once
// The game's shared state on marq-stated over DDS (net::StateClient), for
// the game server (marq/game/game_state.h): every change blocks until the
// server applied it (durable there), queries ask the server. One
// asynchronous watch per XPath it is told about wakes the loop when a device
// writes an inbox event or a controller's watched part changes.
//
// Thread safety: none (the daemon's loop).

#include <chrono>
#include <memory>
#include <string>

#include "marq/game/game_state.h"
#include "marq/net/state_client.h"
#include "marq/net/state_transport.h"

namespace marq::gamed {

class NetworkGameState final : public game::GameState {
public:
    NetworkGameState(const net::TransportConfig& transport, net::ClientOptions options);
    /// Throws marq::Error when no server answered within `wait`.
    void waitForServer(std::chrono::milliseconds wait);
    /// Wakes wait() whenever what `xpath` selects changes (in our group).
    void watch(const std::string& xpath);
    /// Waits up to `timeout`, returning early when a watch fired.
    void wait(std::chrono::milliseconds timeout);

    net::BatchResult change(std::span<const net::Operation> ops) override;
    net::Result query(const net::Operation& op) override;
    const std::string& session() const { return client_->session(); }

private:
    std::shared_ptr<net::StateConnection> connection_;
    std::unique_ptr<net::StateClient> client_;
    bool woken_ = false;
};

}  // namespace marq::gamed
