#pragma once
/// \file
/// The pipeline configuration's `state:` section: this device in the shared
/// game state (marq-stated over DDS, docs/marqd.md "Shared state"). Read
/// from its table (stateSection(), the keys and docs of docs/config.md
/// "state"). Off by default, so the demo needs no server.

#include <filesystem>
#include <string>

#include "marq/net/state_transport.h"

namespace marq::config {
template <typename S>
class Section;
}  // namespace marq::config

namespace marq::net {

struct StateConfig {
    bool enabled = false;
    /// Session name on the server and telemetry key; empty: the host name.
    std::string device;
    /// Interest group (DDS partition marq.g.<group>) of the device's changes.
    std::string group = "default";
    /// Journal of requests made while no server is reachable; empty: kept
    /// in memory only (lost at exit).
    std::filesystem::path offlineDirectory;
    /// Heartbeat, pose and visible markers every frame, best effort.
    bool telemetry = true;
    /// What the device is, in its heartbeat (the staff console shows it).
    std::string role;
    /// The file's `dds:` section (domain, peers, interfaces, security), the
    /// same one marq-stated and `marq state` read; not in stateSection(),
    /// loadTransportConfig reads it.
    TransportConfig transport;
};

/// The table of the `state:` section. Built on first use; immutable after.
const config::Section<StateConfig>& stateSection();

}  // namespace marq::net
