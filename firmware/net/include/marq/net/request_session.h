#pragma once
/// \file
/// One client session of the shared state, independent of the transport:
/// the requests in flight, when and in which order they are sent again, the
/// offline journal, the watches and the replica of what they see. This is
/// the half of the exactly-once protocol (docs/marq-stated.md "Ordering and
/// exactly once") that lives on the device; the server half is
/// state_service.h. A transport adapter (dds/state_client.cpp over DDS)
/// carries RequestMessages out through a RequestOutbox and hands the replies
/// and notices it receives back to the session.
///
/// The rules the session keeps:
/// - ids grow by one per request and never repeat (a boot epoch kept in the
///   offline directory), so the server applies a request sent twice once;
/// - every request names the newest older one still unanswered (`after`)
///   and the oldest unanswered id (`answeredBelow`, the floor below which
///   the server may forget ids);
/// - a resend never overtakes an older unanswered request: when one is
///   overdue, every older sent one goes again first, in id order; and a
///   reply that arrives for a newer request resends the older sent ones that
///   were sent before it (their replies were lost);
/// - an `outOfOrder` reply resends every older request and then that one.
///
/// Ownership: the session borrows the outbox, which must outlive it. It owns
/// its pending requests, results, watches and replica; the views in a
/// RequestMessage it sends point into them and are valid during send() only.
///
/// Thread: none of its own. One thread calls everything, the watch
/// callbacks run inside onReply()/onNotice() on it. The outbox's send()
/// must not call back into the session.
///
/// Allocation: submitting, replying and resending allocate (maps, strings,
/// decoded results); none of it is on a frame's hot path, which only calls
/// submit* and takeResult once per frame.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "marq/net/batch.h"
#include "marq/net/request_messages.h"

namespace marq::net {

class JournalWriter;

/// Where a session's requests go. Implemented by each transport.
class RequestOutbox {
public:
    virtual ~RequestOutbox() = default;
    /// True while a server reads what is sent. While false the session
    /// queues (and journals) modifying requests instead of sending them.
    virtual bool reachable() const = 0;
    /// Sends `request`, or queues it for the transport's next write. The
    /// views in `request` are valid during this call only. A request that
    /// cannot leave after all is reported back with markUnsent().
    virtual void send(const RequestMessage& request) = 0;
};

enum class WatchMode : std::uint8_t { Async = 0, Sync = 1 };

/// values: what the watched XPath selects now (XML of elements, values of attributes).
using WatchCallback = std::function<void(const std::vector<std::string>& values)>;

/// The outcome of a request that finished while nobody was waiting for it
/// (sent and never received, or replayed after being offline).
struct Completion {
    std::uint64_t ticket = 0;
    BatchResult result;
};

struct SessionOptions {
    /// This session's name; empty: "<hostname>-<pid>-<random>". With an
    /// offline directory the name is kept there and reused.
    std::string session;
    /// The interest group this session's changes are evaluated in.
    std::string group = "default";
    /// Where queued requests are journaled while the server is unreachable;
    /// empty: they are queued in memory only.
    std::filesystem::path offlineDirectory;
    /// A request without a reply is sent again once the transport has had
    /// no reply for this long (doubling with each resend, up to 16 times).
    std::chrono::milliseconds retry{1000};
    /// The device the session belongs to, when the transport proves it (DDS
    /// Security: the certificate's subject). Its sessions are named
    /// "OWNER/NAME": a name without that prefix gets it, and the server
    /// accepts a session only from its owner (docs/state.md, "Per-device
    /// rights"). Empty: names are used as given.
    std::string owner;
};

class RequestSession {
public:
    using Clock = std::chrono::steady_clock;
    using Ticket = std::uint64_t;
    /// The session's time source; tests pass a fake one.
    using Now = std::function<Clock::time_point()>;

    /// Reads (and updates) the offline directory: the session name, the boot
    /// epoch and the requests an earlier run journaled but never got an
    /// answer for, which are pending again. Throws marq::Error for an
    /// invalid group or a damaged directory (naming the file and line).
    RequestSession(RequestOutbox& outbox, SessionOptions options, Now now = Clock::now);
    ~RequestSession();
    RequestSession(const RequestSession&) = delete;
    RequestSession& operator=(const RequestSession&) = delete;

    // ---- Requests -------------------------------------------------------
    /// Sends now, or queues (and journals when `modifying`) while the outbox
    /// is unreachable.
    Ticket submitBatch(std::string body, bool modifying);
    Ticket submitScript(std::string_view xml);
    Ticket submitPing();
    /// Registers a local watch and asks the server for it; `local` receives
    /// the id the caller later uses with dropWatch()/submitUnwatch().
    Ticket submitWatch(std::string_view xpath, WatchMode mode, WatchCallback callback,
                       std::uint64_t& local);
    /// Forgets a local watch without asking the server (a watch refused or
    /// timed out).
    void dropWatch(std::uint64_t local);
    /// Forgets a local watch and asks the server to drop it; nullopt when the
    /// server never confirmed it (nothing to ask).
    std::optional<Ticket> submitUnwatch(std::uint64_t local);

    /// The result if its reply arrived (each result is handed out once).
    std::optional<BatchResult> takeResult(Ticket ticket);
    /// Results of requests nobody took (replayed offline requests among them).
    std::vector<Completion> takeCompletions();
    /// True while `ticket` waits for its reply.
    bool isPending(Ticket ticket) const;
    /// Stops waiting for `ticket`, unless it changes the state and
    /// `keepModifying` is set: such a request stays queued and is sent when
    /// a server is back. Returns true when it was kept.
    bool abandon(Ticket ticket, bool keepModifying);

    // ---- Events from the transport --------------------------------------
    /// A reply to this session (the transport routes by ReplyMessage::session).
    void onReply(const ReplyMessage& reply);
    /// A change in this session's group; ignored unless a watch covers it.
    void onNotice(const NoticeMessage& notice);
    /// A server became reachable. `restarted`: it is a new instance, which
    /// has none of this session's watches; they are registered again. Every
    /// pending request is sent again, in id order.
    void serverAppeared(bool restarted);
    /// Resends what is overdue: a sent request once the transport has had no
    /// reply for the retry interval (since the later of its sending and
    /// `lastReplyAt`), with every older sent one before it; and whatever
    /// could not be sent.
    void retryOverdue(Clock::time_point lastReplyAt);
    /// The transport could not write `request` after all: it goes again with
    /// the next retryOverdue().
    void markUnsent(std::uint64_t request);

    // ---- State ----------------------------------------------------------
    /// The last values seen for `xpath` by a watch of this session.
    std::optional<std::vector<std::string>> replica(std::string_view xpath) const;
    /// Requests sent or queued whose reply has not arrived.
    std::size_t pendingCount() const { return pending_.size(); }
    const std::string& name() const { return name_; }
    const std::string& group() const { return options_.group; }

private:
    struct Pending {
        std::uint64_t id = 0;
        RequestKind kind = RequestKind::Batch;
        std::uint8_t mode = 0;
        std::uint64_t watch = 0;
        std::string text, body;
        bool modifying = false;
        bool journaled = false;
        bool sent = false;
        Clock::time_point sentAt{};
        /// Times sent again without an answer: each waits twice as long.
        int resends = 0;
        /// Not the user's: a watch re-registration after a server restart.
        std::uint64_t reRegisters = 0;
    };
    struct LocalWatch {
        std::string xpath;
        WatchMode mode = WatchMode::Async;
        WatchCallback callback;
        std::uint64_t serverId = 0;
    };
    struct ReplicaEntry {
        std::uint64_t seq = 0;
        std::vector<std::string> values;
    };

    std::uint64_t nextId() { return (epoch_ << 32) | ++counter_; }
    Ticket submit(Pending p);
    void transmit(Pending& p);
    void resendUpTo(std::uint64_t newest);
    void finishWatch(const Pending& p, const ReplyMessage& reply, const BatchResult& result);
    void openOfflineDirectory();
    /// `name` under options_.owner ("OWNER/NAME"), unchanged without one.
    std::string ownedName(const std::string& name) const;
    void journal(Pending& p);
    void dropFromJournalIfDone();
    void applyValues(const std::string& xpath, std::uint64_t seq, std::vector<std::string> values,
                     std::uint64_t onlyWatch);

    RequestOutbox& outbox_;
    SessionOptions options_;
    Now now_;
    std::string name_;
    std::uint64_t epoch_ = 1;
    std::uint64_t counter_ = 0;
    std::map<std::uint64_t, Pending> pending_;  // by id: resent in order
    std::map<std::uint64_t, BatchResult> done_;
    std::map<std::uint64_t, std::uint64_t> watchOfTicket_;
    std::map<std::uint64_t, LocalWatch> watches_;  // by local id
    std::map<std::string, ReplicaEntry, std::less<>> replica_;
    std::uint64_t nextLocalWatch_ = 1;
    std::unique_ptr<JournalWriter> offline_;
    std::uint64_t offlineSeq_ = 0;
};

}  // namespace marq::net
