#pragma once
/// \file
/// The state server's request handling without a transport: the server half
/// of the exactly-once protocol (docs/marq-stated.md "Ordering and exactly
/// once"; the client half is request_session.h). It owns the StateStore and
/// the per-session tables (RequestLedger, reply cache, synchronous notes,
/// watch subscriptions) and serves one group of requests at a time:
///
/// - a request already handled (in the ledger, or settled in the store's
///   journal after a restart) is answered from the reply cache, or with
///   "handled before", and not applied again;
/// - a request whose `after` has not been handled comes back `outOfOrder`,
///   unapplied;
/// - everything else is applied, and the whole group made durable with one
///   commit() (one fdatasync) before any reply is handed out.
///
/// A transport adapter (dds/state_server.cpp) takes the requests off the
/// network, calls serve(), then writes the replies and notices it returns.
/// Killing the process between serve() calls, or mid-way through one, is
/// what kill -9 does: the journal keeps every unit the store wrote; the
/// tables here are lost and rebuilt from the requests clients send again.
///
/// Thread: none of its own; one thread calls everything.
/// Allocation: per request (decoded batches, replies, cache entries).

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "marq/net/batch.h"
#include "marq/net/request_ledger.h"
#include "marq/net/request_messages.h"
#include "marq/net/state_store.h"

namespace marq::net {

struct StateServerStats {
    std::uint64_t requests = 0;    ///< taken from the network
    std::uint64_t groups = 0;      ///< group commits (fdatasyncs)
    std::uint64_t duplicates = 0;  ///< requests seen before, answered without applying
    /// Requests that arrived before an older one of their session, sent back unapplied.
    std::uint64_t outOfOrder = 0;
    std::uint64_t rejected = 0;  ///< undecodable or invalid requests
    /// Requests dropped unanswered because they claim a session of another
    /// device than the one that wrote them (DDS Security on; docs/state.md,
    /// "Per-device rights").
    std::uint64_t refused = 0;
    std::uint64_t notices = 0;  ///< asynchronous notices published
    std::uint64_t notes = 0;    ///< synchronous notes queued
    std::uint64_t dropped =
        0;  ///< replies/notices the transport refused (a reader not acknowledging)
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

/// A request and the transport's token for where its reply goes (the DDS
/// adapter's index of the reply partition); the service only copies it.
struct RoutedRequest {
    RequestMessage request;
    std::uint32_t route = 0;
};

struct RoutedReply {
    ReplyMessage reply;
    std::uint32_t route = 0;
};

/// What one group of requests produced, in the order to send it.
struct ServedGroup {
    /// One per accepted request, in request order. The synchronous notes of
    /// a session ride on its last reply of the group.
    std::vector<RoutedReply> replies;
    /// One per change of an asynchronously watched path, in order.
    std::vector<NoticeMessage> notices;
    /// Groups that gained an asynchronous watcher: their notice channel must
    /// exist before the watcher hears back, so it is matched before the
    /// first change.
    std::vector<std::string> asyncWatchGroups;
};

class StateService {
public:
    /// Opens (recovers) the store. Throws marq::Error.
    StateService(StoreOptions store, std::size_t replyCache);

    /// Serves one group: applies what may be applied, commits once, and
    /// returns the replies and notices. `now` marks the sessions as seen.
    /// Throws marq::Error when the store failed (the process must restart).
    ServedGroup serve(std::span<const RoutedRequest> requests,
                      std::chrono::steady_clock::time_point now);

    /// Forgets sessions idle for StoreOptions::sessionIdle here and in the
    /// store, and their cached replies after a few minutes already; checks
    /// at most once a second.
    void expireSessions(std::chrono::steady_clock::time_point now);

    StateStore& store() { return store_; }
    const StateStore& store() const { return store_; }
    StateServerStats& stats() { return stats_; }
    const StateServerStats& stats() const { return stats_; }

private:
    struct CachedReply {
        std::uint64_t id = 0, watch = 0;
        std::string body;
    };
    struct Session {
        /// Requests handled by this server instance (reads included; the
        /// store knows the journaled ones across restarts).
        RequestLedger handled;
        std::deque<CachedReply> cache;  // recent replies, oldest first
        std::vector<NoteMessage> notes;
        std::chrono::steady_clock::time_point lastSeen;
        int watches = 0;  // subscriptions held: such a session is not forgotten
    };
    struct Subscriber {
        std::string session;
        bool sync = false;
    };
    struct WatchEntry {
        std::string group, xpath;
        std::map<std::uint64_t, Subscriber> subscribers;
    };

    /// Answers one request into `group` (not at all without a valid session).
    void serveOne(const RoutedRequest& routed, std::chrono::steady_clock::time_point now,
                  ServedGroup& group);
    BatchResult handle(const RequestMessage& in, Session& session, std::uint64_t& watchOut,
                       ServedGroup& out);
    BatchResult addWatch(const RequestMessage& in, Session& session, std::uint64_t& watchOut,
                         ServedGroup& out);
    BatchResult removeWatch(const RequestMessage& in, Session& session);
    void collectNotifications(ServedGroup& out);
    void attachNotes(ServedGroup& out);

    StoreOptions options_;
    StateStore store_;
    std::size_t replyCache_;
    std::map<std::string, Session, std::less<>> sessions_;
    std::map<WatchId, WatchEntry> entries_;
    std::map<std::pair<std::string, std::string>, WatchId> byKey_;
    std::map<std::uint64_t, WatchId> subscriptions_;
    std::uint64_t nextSubscriber_ = 1;
    std::chrono::steady_clock::time_point lastSweep_{};
    StateServerStats stats_;
};

}  // namespace marq::net
