#include "marq/game/game_state.h"

namespace marq::game {

namespace {
net::StoreOptions optionsFor(const std::filesystem::path& directory) {
    net::StoreOptions options;
    options.directory = directory;
    return options;
}
}  // namespace

LocalGameState::LocalGameState(const std::filesystem::path& directory)
    : store_(optionsFor(directory)) {}

net::BatchResult LocalGameState::change(std::span<const net::Operation> ops) {
    return store_.applyBatch(ops, "game");
}

net::Result LocalGameState::query(const net::Operation& op) { return store_.apply(op, "game"); }

}  // namespace marq::game
