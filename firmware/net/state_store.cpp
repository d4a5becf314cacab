#include "marq/net/state_store.h"

#include <time.h>

#include <algorithm>
#include <initializer_list>
#include <utility>

#include "file_io.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/net/snapshot.h"
#include "marq/net/wire.h"

namespace marq::net {
namespace {
constexpr const char* kSnapshotName = "state.snapshot";
constexpr const char* kJournalName = "state.journal";
constexpr const char* kSessionsName = "state.sessions";
constexpr const char* kScriptsName = "state.scripts";
constexpr std::string_view kSessionsMagicV1 = "MARQSES1";
constexpr std::string_view kSessionsMagicV2 = "MARQSES2";
constexpr std::string_view kSessionsMagic = "MARQSES3";
constexpr std::string_view kScriptsMagic = "MARQSCR1";

/// Writes `data` plus its checksum as `file`, atomically (temp, fsync, rename).
void writeChecked(const std::filesystem::path& file, std::string data) {
    detail::putU32(data, detail::crc32c(data));
    std::filesystem::path temp = file;
    temp += ".tmp";
    {
        const detail::UniqueFd fd(
            ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0640));
        if (fd.get() < 0) throw Error::fromErrno(temp.string() + ": cannot create", errno);
        detail::writeAll(fd.get(), data, temp);
        if (::fsync(fd.get()) != 0) throw Error::fromErrno(temp.string() + ": fsync", errno);
    }
    if (::rename(temp.c_str(), file.c_str()) != 0)
        throw Error::fromErrno(temp.string() + ": rename", errno);
    detail::fsyncDirectory(file.parent_path().empty() ? "." : file.parent_path());
}

/// Reads a file written by writeChecked: the body after the magic, checked.
/// Returns the magic found (one of `magics`), or an empty view if there is no file.
std::string_view readChecked(const std::filesystem::path& file, std::string& data,
                             std::initializer_list<std::string_view> magics, std::size_t& at,
                             std::size_t& body) {
    if (!detail::readFile(file, data)) return {};
    constexpr std::size_t kMagic = 8;
    std::string_view found;
    for (const std::string_view m : magics)
        if (data.size() >= kMagic + 8 && std::string_view(data).substr(0, kMagic) == m) found = m;
    if (found.empty()) {
        throw Error::atByte(file, 0,
                            "unknown header (expected " + std::string(*magics.begin()) + ")");
    }
    body = data.size() - 4;
    if (detail::crc32c(std::string_view(data).substr(0, body)) != detail::getLE(data, body, 4))
        throw Error::atByte(file, body, "checksum mismatch: the file is damaged");
    at = kMagic;
    return found;
}

/// Walks the entries `count:u32 (length:u32 byte*length fixed*extra)*` of a
/// checked file from `at`: `each(bytes, offset of its fixed fields)`.
template <typename Each>
void forEachEntry(const std::filesystem::path& file, const std::string& data, std::size_t at,
                  std::size_t body, std::size_t extra, const char* what, Each&& each) {
    const std::uint64_t count = detail::getLE(data, at, 4);
    at += 4;
    for (std::uint64_t i = 0; i < count; ++i) {
        if (body - at < 4) throw Error::atByte(file, at, std::string("truncated ") + what);
        const std::uint64_t length = detail::getLE(data, at, 4);
        at += 4;
        if (body - at < length + extra)
            throw Error::atByte(file, at, std::string("truncated ") + what);
        each(std::string_view(data).substr(at, length), at + length);
        at += length + extra;
    }
}

}  // namespace

StateStore::StateStore(StoreOptions options) : options_(std::move(options)) {
    if (!options_.directory.empty()) recover();
}

StateStore::~StateStore() = default;

void StateStore::recover() {
    const auto start = std::chrono::steady_clock::now();
    std::error_code ec;
    std::filesystem::create_directories(options_.directory, ec);
    if (ec) throw Error::inFile(options_.directory, "cannot create: " + ec.message());
    const std::filesystem::path snapshotFile = options_.directory / kSnapshotName;
    const std::filesystem::path journalFile = options_.directory / kJournalName;
    const std::int64_t now = nowMs();

    // Sessions and scripts are written before the snapshot, so they may be
    // ahead of it; replaying the journal after it only raises request
    // numbers and registers scripts again in order, which keeps all of it
    // consistent.
    {
        const std::filesystem::path file = options_.directory / kSessionsName;
        std::string data;
        std::size_t at = 0, body = 0;
        const std::string_view magic =
            readChecked(file, data, {kSessionsMagic, kSessionsMagicV2, kSessionsMagicV1}, at, body);
        if (magic == kSessionsMagic) {
            readSessions(file, data, at, body);
        } else if (!magic.empty()) {
            const bool timed = magic == kSessionsMagicV2;
            forEachEntry(
                file, data, at, body, timed ? 16 : 8, "session entry",
                [&](std::string_view session, std::size_t fixed) {
                    SessionMark& mark = lastRequests_[std::string(session)];
                    const std::uint64_t request = detail::getLE(data, fixed, 8);
                    mark.journaled.add(request);
                    mark.journaled.raiseFloor(request);
                    // Without a time (an older file) a session counts as active now.
                    mark.unixMs =
                        timed ? static_cast<std::int64_t>(detail::getLE(data, fixed + 8, 8)) : now;
                });
        }
    }
    {
        const std::filesystem::path file = options_.directory / kScriptsName;
        std::string data;
        std::size_t at = 0, body = 0;
        if (!readChecked(file, data, {kScriptsMagic}, at, body).empty()) {
            forEachEntry(file, data, at, body, 0, "script entry",
                         [&](std::string_view xml, std::size_t end) {
                             const Result added = scripts_.add(xml);
                             if (!added.ok())
                                 throw Error::atByte(file, end - xml.size(),
                                                     "script: " + added.message);
                         });
        }
    }
    if (std::optional<Snapshot> snap = readSnapshot(snapshotFile)) {
        Result loaded = doc_.load(snap->xml);
        if (!loaded.ok()) throw Error::inFile(snapshotFile, loaded.message);
        seq_ = snap->seq;
        recovery_.snapshotSeq = snap->seq;
    }
    const JournalContents journal = readJournal(journalFile);
    for (const JournalRecord& record : journal.records) {
        // Records up to the snapshot are left when a crash came between
        // writing the snapshot and starting the new journal.
        if (record.seq <= seq_) continue;
        if (record.seq != seq_ + 1) {
            throw Error::inFile(journalFile, "unit " + std::to_string(record.seq) +
                                                 " follows unit " + std::to_string(seq_) +
                                                 ": units are missing");
        }
        std::vector<Operation> ops;
        std::string script;
        bool isScript = false;
        try {
            RequestTag tag;
            const std::size_t tagBytes = decodeRequestTag(record.payload, tag);
            const std::string_view unit = std::string_view(record.payload).substr(tagBytes);
            isScript = decodeScriptRegistration(unit, script);
            if (!isScript) ops = decodeBatch(unit, kJournalLimits);
            if (tagBytes > 0) {
                if (tag.unixMs == 0) tag.unixMs = now;
                remember(tag);
            }
        } catch (const Error& e) {
            throw Error::inFile(journalFile,
                                "unit " + std::to_string(record.seq) + ": " + e.what());
        }
        if (isScript) {
            const Result added = scripts_.add(script);
            if (!added.ok()) {
                throw Error::inFile(journalFile,
                                    "unit " + std::to_string(record.seq) +
                                        ": script does not register: " + added.message);
            }
        } else {
            const BatchResult replayed = executeBatch(doc_, ops);
            if (!replayed.ok()) {
                throw Error::inFile(journalFile,
                                    "unit " + std::to_string(record.seq) +
                                        " does not replay: " + replayed.results.back().message);
            }
        }
        seq_ = record.seq;
        ++recovery_.replayed;
    }
    sinceSnapshot_ = recovery_.replayed;
    recovery_.discardedBytes = journal.discardedBytes;
    journal_ = std::make_unique<JournalWriter>(journalFile, journal.validBytes, options_.sync);
    const std::size_t expired = expireIdleSessions();
    recovery_.duration = std::chrono::duration_cast<std::chrono::microseconds>(
        std::chrono::steady_clock::now() - start);
    MARQ_LOG(Info) << options_.directory.string() << ": recovered unit " << seq_ << " (snapshot "
                   << recovery_.snapshotSeq << ", " << recovery_.replayed << " replayed, "
                   << scripts_.size() << " scripts, " << lastRequests_.size() << " sessions, "
                   << expired << " idle sessions forgotten) in " << recovery_.duration.count()
                   << " us";
}

std::int64_t StateStore::nowMs() const {
    if (options_.clock) return options_.clock();
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1000000;
}

void StateStore::readSessions(const std::filesystem::path& file, const std::string& data,
                              std::size_t at, std::size_t body) {
    const auto need = [&](std::size_t bytes) {
        if (body - at < bytes) throw Error::atByte(file, at, "truncated session entry");
    };
    need(4);
    const std::uint64_t count = detail::getLE(data, at, 4);
    at += 4;
    for (std::uint64_t i = 0; i < count; ++i) {
        need(4);
        const std::uint64_t length = detail::getLE(data, at, 4);
        at += 4;
        need(length + 20);
        SessionMark& mark = lastRequests_[data.substr(at, length)];
        at += length;
        const std::uint64_t floor = detail::getLE(data, at, 8);
        mark.unixMs = static_cast<std::int64_t>(detail::getLE(data, at + 8, 8));
        const std::uint64_t ids = detail::getLE(data, at + 16, 4);
        at += 20;
        if (ids > RequestLedger::kMaxIds)
            throw Error::atByte(file, at - 4,
                                std::to_string(ids) + " request ids in one session, at most " +
                                    std::to_string(RequestLedger::kMaxIds));
        need(ids * 8 + 8);
        for (std::uint64_t k = 0; k < ids; ++k, at += 8)
            mark.journaled.add(detail::getLE(data, at, 8));
        mark.journaled.add(detail::getLE(data, at, 8));  // the highest, maybe below the floor
        at += 8;
        mark.journaled.raiseFloor(floor);
    }
    if (at != body) throw Error::atByte(file, at, "unexpected bytes after the session entries");
}

void StateStore::remember(const RequestTag& tag) {
    SessionMark& mark = lastRequests_[tag.session];
    mark.journaled.raiseFloor(std::min(tag.answeredBelow, tag.request));
    if (!mark.journaled.add(tag.request)) {
        MARQ_LOG(Warning) << "session " << tag.session << " has more than "
                          << RequestLedger::kMaxIds
                          << " unanswered requests; the oldest is taken for answered";
    }
    mark.unixMs = std::max(mark.unixMs, tag.unixMs);
}

std::size_t StateStore::expireIdleSessions() {
    if (options_.sessionIdle.count() <= 0) return 0;
    const std::int64_t horizon =
        nowMs() -
        std::chrono::duration_cast<std::chrono::milliseconds>(options_.sessionIdle).count();
    return std::erase_if(lastRequests_,
                         [&](const auto& entry) { return entry.second.unixMs < horizon; });
}

void StateStore::checkUsable() const {
    if (failed_) {
        throw Error("state store: an earlier journal write failed; restart to recover");
    }
}

Result StateStore::runOne(StateDocument& doc, const Operation& op,
                          std::vector<Operation>& applied) const {
    if (op.kind == OpKind::InvokeScript) {
        const Script* script = scripts_.find(op.name);
        if (script == nullptr) {
            return Result::failure(Status::UnknownScript, "no script named \"" + op.name + "\"");
        }
        return script->run(doc, applied);
    }
    Result result = doc.apply(op);
    // Only what changed the document is journaled: replaying the same
    // operations in the same order on the same state gives the same state.
    if (result.ok() && isModifying(op.kind) && result.affected > 0) applied.push_back(op);
    return result;
}

BatchResult StateStore::applyBatch(std::span<const Operation> ops, std::string_view group,
                                   const RequestTag* tag) {
    checkUsable();
    std::vector<Operation> applied;
    const auto run = [&](StateDocument& doc, const Operation& op) {
        return runOne(doc, op, applied);
    };
    const auto mayModify = [&](const Operation& op) {
        if (op.kind != OpKind::InvokeScript) return isModifying(op.kind);
        const Script* script = scripts_.find(op.name);
        return script != nullptr && script->mayModify();
    };
    BatchResult batch = executeBatch(doc_, ops, run, mayModify);
    if (!batch.ok() || applied.empty()) return batch;

    std::string payload = tagUnit(tag);
    if (journal_) payload += encodeBatch(applied, kJournalLimits);
    journalUnit(payload);
    for (Notification& n : watches_.evaluate(group, doc_)) pending_.push_back(std::move(n));
    return batch;
}

std::string StateStore::tagUnit(const RequestTag* tag) {
    if (!tag) return {};
    RequestTag timed = *tag;
    timed.unixMs = nowMs();
    remember(timed);
    return journal_ ? encodeRequestTag(timed) : std::string();
}

void StateStore::journalUnit(const std::string& payload) {
    if (journal_) {
        try {
            journal_->append(seq_ + 1, payload);
        } catch (const Error& e) {
            failed_ = true;
            MARQ_LOG(Error) << "state store: " << e.what();
            throw;
        }
    }
    ++seq_;
    if (journal_ && options_.snapshotEvery > 0 && ++sinceSnapshot_ >= options_.snapshotEvery) {
        // The unit is durable already, so a failed snapshot must not turn its
        // acknowledgement into an error; the next unit tries again.
        try {
            snapshot();
        } catch (const Error& e) {
            MARQ_LOG(Warning) << "state store: periodic snapshot failed: " << e.what();
        }
    }
}

Result StateStore::apply(const Operation& op, std::string_view group) {
    BatchResult batch = applyBatch(std::span<const Operation>(&op, 1), group);
    return std::move(batch.results.back());
}

Result StateStore::registerScript(std::string_view xml, const RequestTag* tag) {
    checkUsable();
    Result added = scripts_.add(xml);
    if (!added.ok()) return added;
    std::string payload = tagUnit(tag);
    if (journal_) payload += encodeScriptRegistration(xml);
    journalUnit(payload);
    return added;
}

Result StateStore::invokeScript(std::string_view name, std::string_view group) {
    Operation op;
    op.kind = OpKind::InvokeScript;
    op.name = name;
    return apply(op, group);
}

Result StateStore::addWatch(std::string_view group, std::string_view xpath, WatchId& id) {
    checkUsable();
    return watches_.add(group, xpath, doc_, id);
}

bool StateStore::removeWatch(WatchId id) { return watches_.remove(id); }

std::vector<Notification> StateStore::takeNotifications() {
    std::vector<Notification> out(std::make_move_iterator(pending_.begin()),
                                  std::make_move_iterator(pending_.end()));
    pending_.clear();
    return out;
}

bool StateStore::isSettled(std::string_view session, std::uint64_t request) const {
    const auto it = lastRequests_.find(session);
    return it != lastRequests_.end() && it->second.journaled.contains(request);
}

std::uint64_t StateStore::lastRequest(std::string_view session) const {
    const auto it = lastRequests_.find(session);
    return it == lastRequests_.end() ? 0 : it->second.journaled.highest();
}

void StateStore::deferSync(bool deferred) {
    if (journal_) journal_->deferSync(deferred);
}

void StateStore::commit() {
    checkUsable();
    if (!journal_) return;
    try {
        journal_->flush();
    } catch (const Error& e) {
        failed_ = true;
        MARQ_LOG(Error) << "state store: " << e.what();
        throw;
    }
}

void StateStore::snapshot() {
    checkUsable();
    if (!journal_) return;
    // Order matters: the snapshot (with its seq) is durable before the
    // journal is emptied; a crash in between leaves records recovery skips.
    // The sessions go first: they must not fall behind the snapshot. But
    // they name requests whose records may still wait for a group commit's
    // sync: make those durable first, or a crash before the snapshot lands
    // would leave requests marked as applied that recovery cannot replay
    // (their retries would then be acknowledged as duplicates and lost).
    journal_->flush();
    expireIdleSessions();
    std::string sessions(kSessionsMagic);
    detail::putU32(sessions, static_cast<std::uint32_t>(lastRequests_.size()));
    for (const auto& [session, mark] : lastRequests_) {
        detail::putU32(sessions, static_cast<std::uint32_t>(session.size()));
        sessions.append(session);
        detail::putU64(sessions, mark.journaled.floor());
        detail::putU64(sessions, static_cast<std::uint64_t>(mark.unixMs));
        detail::putU32(sessions, static_cast<std::uint32_t>(mark.journaled.ids().size()));
        for (const std::uint64_t id : mark.journaled.ids()) detail::putU64(sessions, id);
        detail::putU64(sessions, mark.journaled.highest());
    }
    writeChecked(options_.directory / kSessionsName, std::move(sessions));
    const std::vector<const Script*> registered = scripts_.all();
    std::string scripts(kScriptsMagic);
    detail::putU32(scripts, static_cast<std::uint32_t>(registered.size()));
    for (const Script* script : registered) {
        detail::putU32(scripts, static_cast<std::uint32_t>(script->source().size()));
        scripts.append(script->source());
    }
    writeChecked(options_.directory / kScriptsName, std::move(scripts));
    writeSnapshot(options_.directory / kSnapshotName, seq_, doc_.toXml());
    try {
        journal_->reset();
    } catch (const Error&) {
        // New records might go to a journal whose name is not durable.
        failed_ = true;
        throw;
    }
    sinceSnapshot_ = 0;
}

}  // namespace marq::net
