#pragma once
/// \file
/// The server core of the shared state: the document, its scripts and
/// watches, and — when given a directory — its durable copy. Every change is
/// a unit (one operation, one batch, or one script run); a unit that changed
/// the document is journaled and fdatasync'ed before the call returns, so an
/// acknowledged change survives a crash or power cut. Every `snapshotEvery`
/// units the whole document is written as a snapshot and the journal starts
/// over. Opening a store recovers: last snapshot, then the journal after it.
///
/// Directory layout: `state.snapshot`, `state.journal` (snapshot.h, journal.h),
/// `state.sessions` (each client session's journaled requests at the
/// snapshot (request_ledger.h) and when the last was made: "MARQSES3"
/// count:u32 (length:u32 session answeredBelow:u64 unixMs:i64 ids:u32
/// id:u64*ids highest:u64)* crc:u32; the older "MARQSES2" (length:u32
/// session id:u64 unixMs:i64)* and "MARQSES1" without the time are read as
/// "everything up to id applied"),
/// `state.scripts` (the registered scripts at the snapshot: "MARQSCR1"
/// count:u32 (length:u32 xml)* crc:u32). Registering a script is a journaled
/// unit, so scripts survive a restart like the document does.
///
/// Sessions idle for longer than `sessionIdle` are forgotten. The decision
/// depends only on the last journaled time of each session and the clock, so
/// recovery forgets exactly what the running store would have: nothing
/// comes back after a restart, and nothing younger is lost.
///
/// If writing the journal fails, the in-memory document is ahead of the disk;
/// the store then refuses all further calls (they throw marq::Error) and the
/// server must restart, recovering what was acknowledged.
///
/// Thread safety: none; one server thread owns the store.

#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "marq/net/batch.h"
#include "marq/net/journal.h"
#include "marq/net/operation.h"
#include "marq/net/request_ledger.h"
#include "marq/net/script.h"
#include "marq/net/state_document.h"
#include "marq/net/watch.h"
#include "marq/net/wire.h"

namespace marq::net {

struct StoreOptions {
    /// Where the snapshot and journal live; empty keeps the state in memory only.
    std::filesystem::path directory;
    /// fdatasync every journal record. Off only for benchmarks.
    bool sync = true;
    /// Write a snapshot after this many journaled units (0: only on snapshot()).
    std::uint64_t snapshotEvery = 10000;
    /// A session with no journaled unit for this long is forgotten (0:
    /// never): a request it sends after that is new to the store. Choose it
    /// longer than any device stays offline with requests queued.
    std::chrono::seconds sessionIdle{std::chrono::hours(24 * 7)};
    /// Wall clock in milliseconds since 1970 (CLOCK_REALTIME when empty);
    /// tests pass their own.
    std::function<std::int64_t()> clock{};
};

struct RecoveryReport {
    std::uint64_t snapshotSeq = 0;     ///< 0 when there was no snapshot
    std::size_t replayed = 0;          ///< journal units applied after the snapshot
    std::uint64_t discardedBytes = 0;  ///< torn journal tail cut off
    std::chrono::microseconds duration{0};
};

class StateStore {
public:
    /// Opens (and recovers) the store. Throws marq::Error if the snapshot or
    /// journal is damaged beyond a torn tail, or a journal unit does not replay.
    explicit StateStore(StoreOptions options = {});
    ~StateStore();
    StateStore(const StateStore&) = delete;
    StateStore& operator=(const StateStore&) = delete;

    /// One operation (InvokeScript included) as a unit, made by a client of `group`.
    Result apply(const Operation& op, std::string_view group = {});
    /// All-or-nothing (batch.h); one journal record, one watch evaluation.
    /// With a `tag`, the journal remembers which client request made the
    /// change (lastRequest()), across restarts.
    BatchResult applyBatch(std::span<const Operation> ops, std::string_view group = {},
                           const RequestTag* tag = nullptr);

    /// True when request `request` of `session` must not be applied again:
    /// its unit is journaled, or the session's client declared every request
    /// below a floor answered (RequestTag::answeredBelow) and this one is
    /// below it. Exact, not a high-water mark: a request lost on its way
    /// (with a killed server) is not settled although newer ones are.
    /// Kept in the journal and, at snapshots, in `state.sessions`.
    bool isSettled(std::string_view session, std::uint64_t request) const;
    /// The highest request id of `session` whose change is journaled (0 if none).
    std::uint64_t lastRequest(std::string_view session) const;
    /// Forgets sessions idle for longer than StoreOptions::sessionIdle;
    /// returns how many. Also done on opening and before each snapshot.
    std::size_t expireIdleSessions();
    /// Sessions whose last journaled request is remembered.
    std::size_t sessionCount() const { return lastRequests_.size(); }

    /// Group commit: while deferred, journaled units are written but not yet
    /// fdatasync'ed, and commit() makes all of them durable at once. A server
    /// acknowledges the units of a group only after commit() returned.
    void deferSync(bool deferred);
    void commit();

    /// Registers a Muddleware script (script.h) as a journaled unit: it is
    /// durable like a change (after commit() while sync is deferred) and
    /// registered again on recovery. `tag` as for applyBatch().
    Result registerScript(std::string_view xml, const RequestTag* tag = nullptr);
    const ScriptRegistry& scripts() const { return scripts_; }
    /// UnknownScript names the missing script.
    Result invokeScript(std::string_view name, std::string_view group = {});

    Result addWatch(std::string_view group, std::string_view xpath, WatchId& id);
    bool removeWatch(WatchId id);
    /// Notifications queued since the last call, oldest first.
    std::vector<Notification> takeNotifications();

    /// Writes a snapshot now and starts an empty journal.
    void snapshot();

    const StateDocument& document() const { return doc_; }
    const RecoveryReport& recovery() const { return recovery_; }
    /// The number of the last journaled unit.
    std::uint64_t sequence() const { return seq_; }

private:
    struct SessionMark {
        RequestLedger journaled;  ///< requests whose unit is journaled
        std::int64_t unixMs = 0;  ///< when its last journaled unit was applied
    };
    void recover();
    void checkUsable() const;
    std::int64_t nowMs() const;
    void remember(const RequestTag& tag);
    /// Reads the entries of a "MARQSES3" sessions file from `at` to `body`.
    void readSessions(const std::filesystem::path& file, const std::string& data, std::size_t at,
                      std::size_t body);
    /// Remembers who made the unit now, and returns the journal's tag for it.
    std::string tagUnit(const RequestTag* tag);
    /// Journals one unit (and snapshots when due); the caller has changed memory.
    void journalUnit(const std::string& payload);
    Result runOne(StateDocument& doc, const Operation& op, std::vector<Operation>& applied) const;

    StoreOptions options_;
    StateDocument doc_;
    ScriptRegistry scripts_;
    WatchRegistry watches_;
    std::deque<Notification> pending_;
    std::unique_ptr<JournalWriter> journal_;
    std::uint64_t seq_ = 0;
    std::uint64_t sinceSnapshot_ = 0;
    RecoveryReport recovery_;
    std::map<std::string, SessionMark, std::less<>> lastRequests_;
    bool failed_ = false;
};

}  // namespace marq::net
