#include "local_game_state.h"

namespace marq::exhibit {
namespace {

net::StoreOptions optionsFor(const std::filesystem::path& directory) {
    net::StoreOptions o;
    o.directory = directory;
    // A few changes an hour: a snapshot every 1000 keeps recovery instant.
    o.snapshotEvery = 1000;
    return o;
}

}  // namespace

LocalGameState::LocalGameState(const std::filesystem::path& directory)
    : store_(optionsFor(directory)) {}

net::BatchResult LocalGameState::change(std::span<const net::Operation> ops) {
    return store_.applyBatch(ops, "exhibit");
}

net::Result LocalGameState::query(const net::Operation& op) { return store_.document().query(op); }

}  // namespace marq::exhibit
