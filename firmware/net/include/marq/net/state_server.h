#pragma once
/// \file
/// The state server's core (marq-stated, docs/marq-stated.md): the
/// authoritative StateStore served over DDS. Requests arrive on one reliable
/// topic, each with its session and request id; the server applies what
/// arrived as one group (one fdatasync for all of it), then answers each
/// request on its connection's reply partition and publishes watch notices:
///
/// - asynchronous watches: one Notice per changed (group, xpath), in the
///   group's partition, transient-local so a late joiner reads the current
///   state at once;
/// - synchronous watches: a Note carried by the session's next reply.
///
/// A watch is evaluated only after changes made from its interest group, and
/// one store watch serves every subscriber of the same (group, xpath), so the
/// cost grows with groups and watched paths, not with clients.
///
/// Which requests are applied, and in which order, is decided by the
/// transport-free StateService (state_service.h): a request handled before
/// is not applied again (the cached reply, or after a restart "handled
/// before"), and one whose `after` has not been handled comes back
/// out of order. This class is its DDS adapter.
///
/// Thread safety: one thread calls serveOnce(); wake() may be called from any
/// thread.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>

#include "marq/net/state_service.h"
#include "marq/net/state_store.h"
#include "marq/net/state_transport.h"

namespace marq::net {

struct StateServerConfig {
    TransportConfig transport;
    StoreOptions store;
    /// Most requests applied under one fdatasync.
    std::size_t maxGroup = 1024;
    /// Replies remembered per session for requests sent twice.
    std::size_t replyCache = 32;
};

/// Reads `dds:` (state_transport.h) and `state:` of a YAML file:
///
///     state:
///       directory: /var/lib/marq/state   # journal + snapshots
///       snapshot_every: 10000            # units between snapshots
///       initial: /etc/marq/world.xml     # loaded into an empty store once
///       max_group: 1024                  # requests per group commit
///       session_idle_s: 604800           # forget sessions idle this long (0: never)
StateServerConfig loadStateServerConfig(const std::filesystem::path& yamlFile,
                                        std::filesystem::path* initialDocument = nullptr);

class StateServer {
public:
    /// Opens (recovers) the store and joins the DDS domain. Throws marq::Error.
    explicit StateServer(StateServerConfig config);
    ~StateServer();
    StateServer(const StateServer&) = delete;
    StateServer& operator=(const StateServer&) = delete;

    /// Waits up to `timeout` for requests, serves everything that arrived,
    /// and returns how many requests it served. Throws marq::Error when the
    /// store failed (the process must restart and recover).
    std::size_t serveOnce(std::chrono::milliseconds timeout);
    /// Makes a waiting serveOnce() return early.
    void wake();

    StateStore& store();
    const StateServerStats& stats() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace marq::net
