#include "marq/net/request_session.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <random>
#include <utility>

#include "file_io.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/net/journal.h"
#include "marq/net/wire.h"

namespace marq::net {
namespace {

std::string randomHex(int digits) {
    std::random_device device;
    std::mt19937_64 rng(
        (static_cast<std::uint64_t>(device()) << 32) ^ device() ^
        static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()));
    constexpr char kHex[] = "0123456789abcdef";
    std::string out;
    for (int i = 0; i < digits; ++i) out += kHex[rng() % 16];
    return out;
}

std::string defaultSessionName() {
    char host[64] = "device";
    ::gethostname(host, sizeof host - 1);
    std::string name = std::string(host) + "-" + std::to_string(::getpid()) + "-" + randomHex(8);
    for (char& c : name)
        if (c == '/' || c == '\n') c = '_';
    return name;
}

}  // namespace

RequestSession::RequestSession(RequestOutbox& outbox, SessionOptions options, Now now)
    : outbox_(outbox), options_(std::move(options)), now_(std::move(now)) {
    if (!validGroupName(options_.group)) {
        throw Error("state client: interest group '" + options_.group +
                    "' is not valid (1-64 letters, digits, '_', '-', '.')");
    }
    name_ = options_.session;
    if (!options_.offlineDirectory.empty()) openOfflineDirectory();
    if (name_.empty()) name_ = defaultSessionName();
    name_ = ownedName(name_);
}

std::string RequestSession::ownedName(const std::string& name) const {
    const std::string& owner = options_.owner;
    if (owner.empty() || name.compare(0, owner.size() + 1, owner + "/") == 0) return name;
    return owner + "/" + name;
}

RequestSession::~RequestSession() = default;

// ---- Offline directory ----------------------------------------------------

void RequestSession::openOfflineDirectory() {
    const auto& dir = options_.offlineDirectory;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw Error::inFile(dir, "cannot create: " + ec.message());
    // The session name and a boot epoch: ids of this run are (epoch << 32) + n,
    // above every id of earlier runs, so the server never takes a new request
    // for one it has seen.
    const std::filesystem::path file = dir / "client.session";
    std::string stored;
    if (detail::readFile(file, stored)) {
        const auto newline = stored.find('\n');
        if (newline == std::string::npos)
            throw Error::atLine(file, 1, "expected 'SESSION\\nEPOCH\\n'");
        if (name_.empty()) name_ = stored.substr(0, newline);
        try {
            epoch_ = std::stoull(stored.substr(newline + 1)) + 1;
        } catch (const std::exception&) {
            throw Error::atLine(file, 2, "expected the epoch number");
        }
    } else if (name_.empty()) {
        name_ = defaultSessionName();
    }
    name_ = ownedName(name_);
    const std::string content = name_ + "\n" + std::to_string(epoch_) + "\n";
    std::filesystem::path temp = file;
    temp += ".tmp";
    {
        const detail::UniqueFd fd(
            ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0640));
        if (fd.get() < 0) throw Error::fromErrno(temp.string() + ": cannot create", errno);
        detail::writeAll(fd.get(), content, temp);
        if (::fsync(fd.get()) != 0) throw Error::fromErrno(temp.string() + ": fsync", errno);
    }
    if (::rename(temp.c_str(), file.c_str()) != 0)
        throw Error::fromErrno(temp.string() + ": rename", errno);
    detail::fsyncDirectory(dir);

    // Requests journaled by an earlier run that never got their reply.
    const std::filesystem::path journalFile = dir / "offline.journal";
    const JournalContents contents = readJournal(journalFile);
    for (const JournalRecord& record : contents.records) {
        const std::string& payload = record.payload;
        if (payload.size() < 12)
            throw Error::inFile(journalFile,
                                "record " + std::to_string(record.seq) + " is too short");
        Pending p;
        p.id = detail::getLE(payload, 0, 8);
        const std::uint64_t groupLength = detail::getLE(payload, 8, 4);
        if (payload.size() < 12 + groupLength)
            throw Error::inFile(journalFile,
                                "record " + std::to_string(record.seq) + " is truncated");
        p.body = payload.substr(12 + groupLength);
        p.kind = RequestKind::Batch;
        p.modifying = true;
        p.journaled = true;
        pending_[p.id] = std::move(p);
        offlineSeq_ = record.seq;
    }
    if (!contents.records.empty()) {
        MARQ_LOG(Notice) << journalFile.string() << ": " << contents.records.size()
                         << " offline requests to replay";
    }
    offline_ = std::make_unique<JournalWriter>(journalFile, contents.validBytes, true);
}

void RequestSession::journal(Pending& p) {
    if (!offline_ || !p.modifying || p.journaled) return;
    std::string payload;
    detail::putU64(payload, p.id);
    detail::putU32(payload, static_cast<std::uint32_t>(options_.group.size()));
    payload += options_.group;
    payload += p.body;
    offline_->append(++offlineSeq_, payload);
    p.journaled = true;
}

void RequestSession::dropFromJournalIfDone() {
    if (!offline_ || offlineSeq_ == 0) return;
    for (const auto& [id, p] : pending_)
        if (p.journaled) return;
    offline_->reset();
    offlineSeq_ = 0;
}

// ---- Sending --------------------------------------------------------------

void RequestSession::transmit(Pending& p) {
    // Every id below the oldest pending one has its answer (or was given up
    // on): the server may forget them. And this one must follow the newest
    // older request still unanswered.
    const auto self = pending_.find(p.id);
    RequestMessage m;
    m.session = name_;
    m.id = p.id;
    m.answeredBelow = pending_.begin()->first;
    m.after = self == pending_.begin() ? 0 : std::prev(self)->first;
    m.group = options_.group;
    m.kind = p.kind;
    m.mode = p.mode;
    m.watch = p.watch;
    m.text = p.text;
    m.body = p.body;
    p.sent = true;
    p.sentAt = now_();
    outbox_.send(m);
}

RequestSession::Ticket RequestSession::submit(Pending p) {
    p.id = nextId();
    auto& slot = pending_[p.id] = std::move(p);
    if (outbox_.reachable()) {
        transmit(slot);
    } else {
        journal(slot);
    }
    return slot.id;
}

RequestSession::Ticket RequestSession::submitBatch(std::string body, bool modifying) {
    Pending p;
    p.kind = RequestKind::Batch;
    p.body = std::move(body);
    p.modifying = modifying;
    return submit(std::move(p));
}

RequestSession::Ticket RequestSession::submitScript(std::string_view xml) {
    Pending p;
    p.kind = RequestKind::RegisterScript;
    p.text = xml;
    return submit(std::move(p));
}

RequestSession::Ticket RequestSession::submitPing() {
    Pending p;
    p.kind = RequestKind::Ping;
    return submit(std::move(p));
}

RequestSession::Ticket RequestSession::submitWatch(std::string_view xpath, WatchMode mode,
                                                   WatchCallback callback, std::uint64_t& local) {
    local = nextLocalWatch_++;
    watches_[local] = LocalWatch{std::string(xpath), mode, std::move(callback), 0};
    Pending p;
    p.kind = RequestKind::AddWatch;
    p.mode = static_cast<std::uint8_t>(mode);
    p.text = xpath;
    const Ticket ticket = submit(std::move(p));
    watchOfTicket_[ticket] = local;
    return ticket;
}

void RequestSession::dropWatch(std::uint64_t local) {
    watches_.erase(local);
    std::erase_if(watchOfTicket_, [&](const auto& entry) { return entry.second == local; });
}

std::optional<RequestSession::Ticket> RequestSession::submitUnwatch(std::uint64_t local) {
    const auto it = watches_.find(local);
    if (it == watches_.end()) return std::nullopt;
    const std::uint64_t serverId = it->second.serverId;
    dropWatch(local);
    if (serverId == 0) return std::nullopt;
    Pending p;
    p.kind = RequestKind::RemoveWatch;
    p.watch = serverId;
    return submit(std::move(p));
}

// ---- Results --------------------------------------------------------------

std::optional<BatchResult> RequestSession::takeResult(Ticket ticket) {
    const auto it = done_.find(ticket);
    if (it == done_.end()) return std::nullopt;
    BatchResult r = std::move(it->second);
    done_.erase(it);
    return r;
}

std::vector<Completion> RequestSession::takeCompletions() {
    std::vector<Completion> out;
    for (auto& [id, result] : done_) out.push_back(Completion{id, std::move(result)});
    done_.clear();
    return out;
}

bool RequestSession::isPending(Ticket ticket) const { return pending_.count(ticket) != 0; }

bool RequestSession::abandon(Ticket ticket, bool keepModifying) {
    const auto p = pending_.find(ticket);
    if (p == pending_.end()) return false;
    if (p->second.modifying && keepModifying) return true;
    pending_.erase(p);
    watchOfTicket_.erase(ticket);
    return false;
}

// ---- Transport events -----------------------------------------------------

void RequestSession::serverAppeared(bool restarted) {
    if (restarted) {
        // Watches are session state the new server does not have.
        for (auto& [local, w] : watches_) {
            Pending p;
            p.kind = RequestKind::AddWatch;
            p.mode = static_cast<std::uint8_t>(w.mode);
            p.text = w.xpath;
            p.reRegisters = local;
            p.id = nextId();
            pending_[p.id] = std::move(p);
        }
    }
    for (auto& [id, p] : pending_) transmit(p);
}

void RequestSession::retryOverdue(Clock::time_point lastReplyAt) {
    // A reliable transport (DDS) delivers what a reachable server reads: a
    // resend is for a reply the server could not write, or a server that
    // went quiet.
    // While the transport still gets replies, its requests are in a
    // busy server's queue, in order, and every resend would lengthen
    // that queue; and each resend waits twice as long as the one before.
    const Clock::time_point now = now_();
    std::uint64_t newestOverdue = 0;
    for (const auto& [id, p] : pending_) {
        if (!p.sent) continue;
        const auto quiet = now - std::max(p.sentAt, lastReplyAt);
        if (quiet >= options_.retry * (1 << std::min(p.resends, 4))) newestOverdue = id;
    }
    // The server applies a session's requests in the order it reads them,
    // and one only after the older one it names (`after`): a resend that
    // overtook an older unanswered request would come back unapplied. So
    // every older sent request goes again first, in id order.
    for (auto& [id, p] : pending_) {
        if (!p.sent) {
            transmit(p);
        } else if (id <= newestOverdue) {
            transmit(p);
            ++p.resends;
        }
    }
}

void RequestSession::markUnsent(std::uint64_t request) {
    const auto p = pending_.find(request);
    if (p != pending_.end()) p->second.sent = false;
}

void RequestSession::resendUpTo(std::uint64_t newest) {
    for (auto& [older, q] : pending_) {
        if (older > newest) break;
        transmit(q);
    }
}

void RequestSession::onReply(const ReplyMessage& reply) {
    for (const NoteMessage& note : reply.notes) applyValues(note.xpath, 0, note.values, note.watch);
    const auto it = pending_.find(reply.id);
    if (it == pending_.end()) return;  // a reply to a request sent twice
    if (reply.outOfOrder) {
        // An older request was lost with a server that went away: all the
        // older ones go again, in order, and this one behind them.
        resendUpTo(reply.id);
        return;
    }
    BatchResult result;
    try {
        result = decodeBatchResult(reply.body);
    } catch (const Error& e) {
        result.status = Status::InvalidArgument;
        result.results.push_back(Result::failure(Status::InvalidArgument,
                                                 std::string("undecodable reply: ") + e.what()));
    }
    Pending p = std::move(it->second);
    pending_.erase(it);
    // A session's requests are answered in the order the server read them.
    // An older request sent before this one and still unanswered had its
    // reply lost (the server could not write it): send it again now.
    for (auto& [older, q] : pending_) {
        if (older >= p.id) break;
        if (q.sent && q.sentAt <= p.sentAt) {
            transmit(q);
            ++q.resends;
        }
    }
    if (p.kind == RequestKind::AddWatch && result.ok()) finishWatch(p, reply, result);
    watchOfTicket_.erase(p.id);
    if (p.reRegisters == 0) done_[p.id] = std::move(result);
    dropFromJournalIfDone();
}

void RequestSession::finishWatch(const Pending& p, const ReplyMessage& reply,
                                 const BatchResult& result) {
    std::uint64_t local = p.reRegisters;
    if (local == 0) {
        const auto t = watchOfTicket_.find(p.id);
        if (t != watchOfTicket_.end()) local = t->second;
    }
    const auto w = watches_.find(local);
    if (w == watches_.end()) return;
    w->second.serverId = reply.watch;
    if (!result.results.empty())
        applyValues(w->second.xpath, reply.seq, result.results.front().values,
                    p.reRegisters != 0 ? reply.watch : std::uint64_t{1} << 63);
}

void RequestSession::onNotice(const NoticeMessage& notice) {
    bool watched = false;
    for (const auto& [local, w] : watches_) watched = watched || w.xpath == notice.xpath;
    if (!watched) return;
    applyValues(notice.xpath, notice.seq, notice.values, 0);
}

void RequestSession::applyValues(const std::string& xpath, std::uint64_t seq,
                                 std::vector<std::string> values, std::uint64_t onlyWatch) {
    ReplicaEntry& entry = replica_[xpath];
    if (seq != 0 && seq < entry.seq) return;  // older than what we have
    if (seq != 0 && seq == entry.seq && entry.values == values) return;
    entry.seq = std::max(entry.seq, seq);
    entry.values = std::move(values);
    for (auto& [local, w] : watches_) {
        if (w.xpath != xpath) continue;
        if (onlyWatch != 0 && w.serverId != onlyWatch) continue;
        if (onlyWatch == 0 && w.mode != WatchMode::Async) continue;
        if (w.callback) w.callback(entry.values);
    }
}

std::optional<std::vector<std::string>> RequestSession::replica(std::string_view xpath) const {
    const auto it = replica_.find(xpath);
    if (it == replica_.end()) return std::nullopt;
    return it->second.values;
}

}  // namespace marq::net
