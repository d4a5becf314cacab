#pragma once
// The game state kept on the exhibit controller itself: a net::StateStore
// with a directory, so every change is journaled (fdatasync) before it
// counts and the controller restarts from its last known state, with or
// without a network. The DDS client replaces this class behind
// GameStatePort when the exhibit joins the museum's game server.

#include <filesystem>
#include <string>

#include "exhibit_controller.h"
#include "marq/net/state_store.h"

namespace marq::exhibit {

class LocalGameState final : public GameStatePort {
public:
    /// `directory` empty: in memory only (tests).
    explicit LocalGameState(const std::filesystem::path& directory);
    net::BatchResult change(std::span<const net::Operation> ops) override;
    net::Result query(const net::Operation& op) override;
    std::string xml() const { return store_.document().toXml(); }
    const net::RecoveryReport& recovery() const { return store_.recovery(); }

private:
    net::StateStore store_;
};

}  // namespace marq::exhibit
