#pragma once
/// \file
/// The shared state as the game server sees it: two calls, so that the
/// server runs the same on marq-stated over DDS (services/game) and on a
/// local store (tests, `marq chart run`, `marq bench game`).
///
/// Thread safety: none; the game server's loop owns it.

#include <filesystem>
#include <span>
#include <string>

#include "marq/net/batch.h"
#include "marq/net/operation.h"
#include "marq/net/state_store.h"

namespace marq::game {

class GameState {
public:
    virtual ~GameState() = default;
    /// All-or-nothing; durable when it returns Ok.
    virtual net::BatchResult change(std::span<const net::Operation> ops) = 0;
    virtual net::Result query(const net::Operation& op) = 0;
};

/// A net::StateStore in this process: journaled in `directory` (fdatasync
/// per unit), or in memory when it is empty.
class LocalGameState final : public GameState {
public:
    explicit LocalGameState(const std::filesystem::path& directory = {});
    net::BatchResult change(std::span<const net::Operation> ops) override;
    net::Result query(const net::Operation& op) override;
    net::StateStore& store() { return store_; }

private:
    net::StateStore store_;
};

}  // namespace marq::game
