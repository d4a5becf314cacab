#include "marq/net/state_store.h"

#include <algorithm>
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
constexpr std::string_view kSessionsMagic = "MARQSES1";

void writeSessions(const std::filesystem::path& file,
                   const std::map<std::string, std::uint64_t, std::less<>>& sessions) {
    std::string data(kSessionsMagic);
    detail::putU32(data, static_cast<std::uint32_t>(sessions.size()));
    for (const auto& [session, request] : sessions) {
        detail::putU32(data, static_cast<std::uint32_t>(session.size()));
        data.append(session);
        detail::putU64(data, request);
    }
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

void readSessions(const std::filesystem::path& file,
                  std::map<std::string, std::uint64_t, std::less<>>& sessions) {
    std::string data;
    if (!detail::readFile(file, data)) return;
    const auto bad = [&](std::size_t at, const std::string& what) {
        return Error::atByte(file, at, what);
    };
    if (data.size() < kSessionsMagic.size() + 8 ||
        std::string_view(data).substr(0, kSessionsMagic.size()) != kSessionsMagic) {
        throw bad(0, "not a marq sessions file (expected header MARQSES1)");
    }
    const std::size_t body = data.size() - 4;
    if (detail::crc32c(std::string_view(data).substr(0, body)) != detail::getLE(data, body, 4))
        throw bad(body, "sessions checksum mismatch: the file is damaged");
    std::size_t at = kSessionsMagic.size();
    const std::uint64_t count = detail::getLE(data, at, 4);
    at += 4;
    for (std::uint64_t i = 0; i < count; ++i) {
        if (body - at < 4) throw bad(at, "truncated session entry");
        const std::uint64_t length = detail::getLE(data, at, 4);
        at += 4;
        if (body - at < length + 8) throw bad(at, "truncated session entry");
        std::string session = data.substr(at, length);
        at += length;
        sessions[std::move(session)] = detail::getLE(data, at, 8);
        at += 8;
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

    // Written before the snapshot, so it may be ahead of it; the journal's
    // tags below only ever raise the numbers, which keeps both consistent.
    readSessions(options_.directory / kSessionsName, lastRequests_);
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
        try {
            RequestTag tag;
            const std::size_t tagBytes = decodeRequestTag(record.payload, tag);
            ops = decodeBatch(std::string_view(record.payload).substr(tagBytes), kJournalLimits);
            if (tagBytes > 0) {
                std::uint64_t& last = lastRequests_[tag.session];
                last = std::max(last, tag.request);
            }
        } catch (const Error& e) {
            throw Error::inFile(journalFile,
                                "unit " + std::to_string(record.seq) + ": " + e.what());
        }
        const BatchResult replayed = executeBatch(doc_, ops);
        if (!replayed.ok()) {
            throw Error::inFile(journalFile,
                                "unit " + std::to_string(record.seq) +
                                    " does not replay: " + replayed.results.back().message);
        }
        seq_ = record.seq;
        ++recovery_.replayed;
    }
    sinceSnapshot_ = recovery_.replayed;
    recovery_.discardedBytes = journal.discardedBytes;
    journal_ = std::make_unique<JournalWriter>(journalFile, journal.validBytes, options_.sync);
    recovery_.duration = std::chrono::duration_cast<std::chrono::microseconds>(
        std::chrono::steady_clock::now() - start);
    MARQ_LOG(Info) << options_.directory.string() << ": recovered unit " << seq_ << " (snapshot "
                   << recovery_.snapshotSeq << ", " << recovery_.replayed << " replayed) in "
                   << recovery_.duration.count() << " us";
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

    if (journal_) {
        try {
            std::string payload = tag ? encodeRequestTag(*tag) : std::string();
            payload += encodeBatch(applied, kJournalLimits);
            journal_->append(seq_ + 1, payload);
        } catch (const Error& e) {
            failed_ = true;
            MARQ_LOG(Error) << "state store: " << e.what();
            throw;
        }
    }
    ++seq_;
    if (tag) {
        std::uint64_t& last = lastRequests_[tag->session];
        last = std::max(last, tag->request);
    }
    for (Notification& n : watches_.evaluate(group, doc_)) pending_.push_back(std::move(n));
    if (journal_ && options_.snapshotEvery > 0 && ++sinceSnapshot_ >= options_.snapshotEvery) {
        // The unit is durable already, so a failed snapshot must not turn its
        // acknowledgement into an error; the next unit tries again.
        try {
            snapshot();
        } catch (const Error& e) {
            MARQ_LOG(Warning) << "state store: periodic snapshot failed: " << e.what();
        }
    }
    return batch;
}

Result StateStore::apply(const Operation& op, std::string_view group) {
    BatchResult batch = applyBatch(std::span<const Operation>(&op, 1), group);
    return std::move(batch.results.back());
}

Result StateStore::registerScript(std::string_view xml) {
    checkUsable();
    return scripts_.add(xml);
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

std::uint64_t StateStore::lastRequest(std::string_view session) const {
    const auto it = lastRequests_.find(session);
    return it == lastRequests_.end() ? 0 : it->second;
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
    writeSessions(options_.directory / kSessionsName, lastRequests_);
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
