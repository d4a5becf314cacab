#include "network_game_state.h"

#include "marq/base/error.h"

namespace marq::gamed {

NetworkGameState::NetworkGameState(const net::TransportConfig& transport,
                                   net::ClientOptions options)
    : connection_(std::make_shared<net::StateConnection>(transport)),
      client_(std::make_unique<net::StateClient>(connection_, std::move(options))) {}

void NetworkGameState::waitForServer(std::chrono::milliseconds wait) {
    if (!connection_->waitForServer(wait))
        throw Error("no state server (marq-stated) answered within " +
                    std::to_string(wait.count()) + " ms");
}

void NetworkGameState::watch(const std::string& xpath) {
    client_->watch(xpath, net::WatchMode::Async,
                   [this](const std::vector<std::string>&) { woken_ = true; });
}

void NetworkGameState::wait(std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    woken_ = false;
    connection_->poll();
    while (!woken_) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            until - std::chrono::steady_clock::now());
        if (left.count() <= 0) return;
        connection_->wait(left);
    }
}

net::BatchResult NetworkGameState::change(std::span<const net::Operation> ops) {
    net::StateRequest request;
    for (const net::Operation& op : ops) request.add(op);
    return client_->apply(request);
}

net::Result NetworkGameState::query(const net::Operation& op) { return client_->apply(op); }

}  // namespace marq::gamed
