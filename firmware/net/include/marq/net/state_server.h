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
/// A request whose id is at or below the last one seen from its session is
/// not applied again: it gets the cached reply, or — after a restart —
/// "applied already". The journal keeps the last journaled id per session.
///
/// Thread safety: one thread calls serveOnce(); wake() may be called from any
/// thread.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>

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

struct StateServerStats {
    std::uint64_t requests = 0;    ///< taken from the network
    std::uint64_t groups = 0;      ///< group commits (fdatasyncs)
    std::uint64_t duplicates = 0;  ///< requests seen before, answered without applying
    /// Requests that arrived before an older one of their session, sent back unapplied.
    std::uint64_t outOfOrder = 0;
    std::uint64_t rejected = 0;  ///< undecodable or invalid requests
    std::uint64_t notices = 0;   ///< asynchronous notices published
    std::uint64_t notes = 0;     ///< synchronous notes queued
    std::uint64_t dropped = 0;   ///< replies/notices DDS refused (a reader not acknowledging)
    std::uint64_t samples = 0;   ///< request samples (a connection's batch each)
    std::uint64_t expired = 0;   ///< idle sessions forgotten (server table and store)
    std::uint64_t sessions = 0;  ///< sessions in the server's table at the last sweep
    /// From a request sample's write to the server taking it (transport and
    /// queue), summed over samples and the largest: where a backlog builds.
    std::uint64_t waitSumUs = 0, waitMaxUs = 0;
    /// Time spent applying groups, making them durable (fdatasync), and
    /// writing replies and notices.
    std::uint64_t applyUs = 0, commitUs = 0, sendUs = 0;
};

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
