#include "marq/net/state_client.h"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <random>
#include <set>
#include <utility>

#include "../file_io.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/net/journal.h"
#include "marq/net/wire.h"
#include "state_protocol.h"

namespace marq::net {
namespace {

using Clock = std::chrono::steady_clock;

std::string randomHex(int digits) {
    std::random_device device;
    std::mt19937_64 rng((static_cast<std::uint64_t>(device()) << 32) ^ device() ^
                        static_cast<std::uint64_t>(Clock::now().time_since_epoch().count()));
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
    StateClient::WatchCallback callback;
    std::uint64_t serverId = 0;
};

struct ReplicaEntry {
    std::uint64_t seq = 0;
    std::vector<std::string> values;
};

/// A request on its way out, owned until the connection writes it.
struct Outbound {
    std::string session, group, text, body;
    std::uint64_t id = 0, answeredBelow = 0, after = 0, watch = 0;
    std::uint8_t kind = 0, mode = 0;
};

struct NoticeReader {
    dds::Entity subscriber;
    dds::Reader<marq_state_Notice> reader;
};

}  // namespace

struct StateClient::Impl {
    Impl(std::shared_ptr<StateConnection> c, ClientOptions o);
    ~Impl();

    std::uint64_t nextId() { return (epoch << 32) | ++counter; }
    void transmit(Pending& p);
    Ticket submit(Pending p);
    void onReply(const marq_state_Reply& reply);
    void onNotice(const marq_state_Notice& notice);
    void resendAll(bool serverRestarted);
    void retryOverdue(Clock::time_point now);
    void openOfflineDirectory();
    void journal(Pending& p);
    void dropFromJournalIfDone();
    BatchResult waitFor(Ticket ticket, bool forgetOnTimeout);
    void applyValues(const std::string& xpath, std::uint64_t seq, std::vector<std::string> values,
                     std::uint64_t onlyWatch);

    std::shared_ptr<StateConnection> connection;
    ClientOptions options;
    std::string session;
    std::uint64_t epoch = 1;
    std::uint64_t counter = 0;
    std::map<std::uint64_t, Pending> pending;  // by id: resent in order
    std::map<std::uint64_t, BatchResult> done;
    std::map<std::uint64_t, std::uint64_t> watchIdOfTicket;
    std::map<std::uint64_t, LocalWatch> watches;  // by local id
    std::map<std::string, ReplicaEntry, std::less<>> replica;
    std::uint64_t nextLocalWatch = 1;
    std::unique_ptr<JournalWriter> offline;
    std::uint64_t offlineSeq = 0;
};

struct StateConnection::Impl {
    explicit Impl(const TransportConfig& c)
        : config(c),
          id(randomHex(16)),
          participant(dds::Domain::acquire(config.domain, cycloneConfigXml(config)),
                      dds::Qos().lease(config.lease)),
          requestTopic(dds::createTopic(participant, marq_state_RequestBatch_desc,
                                        protocol::requestTopic(config.topicPrefix),
                                        protocol::requestQos())),
          replyTopic(dds::createTopic(participant, marq_state_ReplyBatch_desc,
                                      protocol::replyTopic(config.topicPrefix),
                                      protocol::replyWriterQos())),
          noticeTopic(dds::createTopic(participant, marq_state_Notice_desc,
                                       protocol::noticeTopic(config.topicPrefix),
                                       protocol::noticeWriterQos())),
          requests(participant.get(), requestTopic, protocol::requestQos()),
          replySubscriber(dds::createSubscriber(
              participant, dds::Qos().partitions({protocol::replyPartition(id)}))),
          replies(replySubscriber.get(), replyTopic, protocol::replyReaderQos()),
          waitset(participant) {
        waitset.attachReader(replies.get(), 1);
    }

    void ensureNoticeReader(const std::string& group) {
        if (noticeReaders.count(group) != 0) return;
        NoticeReader nr;
        nr.subscriber = dds::createSubscriber(
            participant, dds::Qos().partitions({protocol::groupPartition(group)}));
        nr.reader = dds::Reader<marq_state_Notice>(nr.subscriber.get(), noticeTopic,
                                                   protocol::noticeReaderQos());
        waitset.attachReader(nr.reader.get(), 2);
        noticeReaders.emplace(group, std::move(nr));
    }

    /// Queues one request; written at once unless a Batch holds the connection.
    void write(const Pending& p, std::uint64_t answeredBelow, std::uint64_t after,
               const std::string& session, const std::string& group) {
        const std::size_t bytes = session.size() + group.size() + p.text.size() + p.body.size();
        if (!outbox.empty() && outboxBytes + bytes > protocol::kMaxBatchBytes) flush();
        outbox.push_back(Outbound{session, group, p.text, p.body, p.id, answeredBelow, after,
                                  p.watch, static_cast<std::uint8_t>(p.kind), p.mode});
        outboxBytes += bytes;
        if (holds == 0 || outbox.size() >= protocol::kMaxBatchRequests) flush();
    }

    /// Writes everything queued as one sample, in order.
    void flush() {
        if (outbox.empty()) return;
        std::vector<marq_state_Request> raw(outbox.size());
        for (std::size_t i = 0; i < outbox.size(); ++i) {
            const Outbound& o = outbox[i];
            marq_state_Request& r = raw[i];
            r.session = protocol::cstr(o.session);
            r.id = o.id;
            r.answered_below = o.answeredBelow;
            r.after = o.after;
            r.group = protocol::cstr(o.group);
            r.kind = o.kind;
            r.mode = o.mode;
            r.watch = o.watch;
            r.text = protocol::cstr(o.text);
            r.body = protocol::octetsOf(o.body);
        }
        marq_state_RequestBatch sample{};
        sample.connection = protocol::cstr(id);
        sample.reply_to = protocol::cstr(replyPartition);
        sample.requests._length = sample.requests._maximum = static_cast<uint32_t>(raw.size());
        sample.requests._buffer = raw.data();
        sample.requests._release = false;
        try {
            requests.write(sample);
        } catch (const Error& e) {
            // Flow control: the server has not acknowledged what we sent for
            // a second. Nothing is lost; the requests stay pending and go
            // out again with the next retry.
            MARQ_LOG(Warning) << "state client: " << outbox.size() << " requests not sent yet ("
                              << e.what() << "); retrying";
            for (const Outbound& o : outbox) markUnsent(o.session, o.id);
        }
        outbox.clear();
        outboxBytes = 0;
    }

    void markUnsent(const std::string& session, std::uint64_t request);

    /// Which server instances are matched: a new one means a restart (or a
    /// second server), and session state (watches) must be registered again.
    std::set<dds_instance_handle_t> matchedServers() const {
        dds_instance_handle_t handles[16];
        const dds_return_t n = dds_get_matched_subscriptions(requests.get(), handles, 16);
        std::set<dds_instance_handle_t> out;
        for (dds_return_t i = 0; i < std::min<dds_return_t>(n, 16); ++i) out.insert(handles[i]);
        return out;
    }

    void poll() {
        flush();
        // Whatever is sent again below goes out as one sample.
        ++holds;
        try {
            pollHeld();
        } catch (...) {
            --holds;
            throw;
        }
        if (--holds == 0) flush();
    }

    void pollHeld() {
        const std::uint32_t total = requests.totalMatches();
        if (total != lastTotalMatches) {
            lastTotalMatches = total;
            const std::set<dds_instance_handle_t> now = matchedServers();
            bool restarted = false;
            for (const auto h : now) restarted = restarted || known.count(h) == 0;
            known.insert(now.begin(), now.end());
            if (!now.empty()) {
                MARQ_LOG(Info) << "state server " << (restarted ? "appeared" : "reachable again")
                               << "; resending what it has not answered";
                for (auto& [session, client] : clients) client->resendAll(restarted);
            }
        }
        // Drain everything: a backlog left behind would delay the reply a
        // blocking call waits for.
        while (replies.take(
                   [&](const marq_state_ReplyBatch& batch, const dds_sample_info_t&) {
                       lastReplyAt = Clock::now();
                       for (std::uint32_t i = 0; i < batch.replies._length; ++i) {
                           const marq_state_Reply& reply = batch.replies._buffer[i];
                           const auto it = clients.find(protocol::str(reply.session));
                           if (it != clients.end()) it->second->onReply(reply);
                       }
                   },
                   8) > 0) {
        }
        for (auto& entry : noticeReaders) {
            const std::string& group = entry.first;
            while (entry.second.reader.take(
                       [&](const marq_state_Notice& notice, const dds_sample_info_t&) {
                           for (auto& [session, client] : clients)
                               if (client->options.group == group) client->onNotice(notice);
                       }) > 0) {
            }
        }
        // Retries are due after a second or so; checking every 50 ms keeps a
        // poll cheap with hundreds of sessions on one connection.
        const auto now = Clock::now();
        if (now - lastRetryCheck >= std::chrono::milliseconds(50) &&
            requests.matchedReaders() > 0) {
            lastRetryCheck = now;
            for (auto& [session, client] : clients) client->retryOverdue(now);
        }
    }

    TransportConfig config;
    std::string id;
    std::string replyPartition = protocol::replyPartition(id);
    dds::Participant participant;
    dds::Entity requestTopic, replyTopic, noticeTopic;
    dds::Writer<marq_state_RequestBatch> requests;
    dds::Entity replySubscriber;
    dds::Reader<marq_state_ReplyBatch> replies;
    std::map<std::string, NoticeReader> noticeReaders;
    dds::WaitSet waitset;
    std::map<std::string, StateClient::Impl*> clients;
    std::uint32_t lastTotalMatches = 0;
    std::set<dds_instance_handle_t> known;
    Clock::time_point lastRetryCheck{};
    /// When a reply last arrived: while replies keep coming, the server is
    /// busy, not gone.
    Clock::time_point lastReplyAt{};
    std::vector<Outbound> outbox;
    std::size_t outboxBytes = 0;
    int holds = 0;
};

void StateConnection::Impl::markUnsent(const std::string& session, std::uint64_t request) {
    const auto client = clients.find(session);
    if (client == clients.end()) return;
    const auto p = client->second->pending.find(request);
    if (p != client->second->pending.end()) p->second.sent = false;
}

// ---- StateConnection ------------------------------------------------------

StateConnection::StateConnection(const TransportConfig& config)
    : impl_(std::make_unique<Impl>(config)) {}
StateConnection::~StateConnection() = default;
bool StateConnection::serverReachable() const { return impl_->requests.matchedReaders() > 0; }
void StateConnection::poll() { impl_->poll(); }
void StateConnection::wait(std::chrono::milliseconds timeout) {
    impl_->waitset.wait(timeout);
    impl_->poll();
}
bool StateConnection::waitForServer(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (!serverReachable()) {
        if (Clock::now() >= deadline) return false;
        ::usleep(5000);
    }
    poll();
    return true;
}
const std::string& StateConnection::id() const { return impl_->id; }
void StateConnection::flush() { impl_->flush(); }

StateConnection::Batch StateConnection::batch() { return Batch(impl_.get()); }
StateConnection::Batch::Batch(Impl* connection) : connection_(connection) { ++connection_->holds; }
StateConnection::Batch::~Batch() {
    if (connection_ != nullptr && --connection_->holds == 0) connection_->flush();
}

// ---- StateRequest ---------------------------------------------------------

namespace {
Operation makeOp(OpKind kind, std::string_view xpath, bool onlyFirst) {
    Operation op;
    op.kind = kind;
    op.xpath = xpath;
    op.onlyFirst = onlyFirst;
    return op;
}
}  // namespace

StateRequest& StateRequest::add(Operation op) {
    ops_.push_back(std::move(op));
    return *this;
}
StateRequest& StateRequest::getElement(std::string_view xpath, bool onlyFirst) {
    return add(makeOp(OpKind::GetElement, xpath, onlyFirst));
}
StateRequest& StateRequest::getElementExists(std::string_view xpath) {
    return add(makeOp(OpKind::GetElementExists, xpath, false));
}
StateRequest& StateRequest::addElement(std::string_view xpath, std::string_view xml,
                                       bool onlyFirst) {
    Operation op = makeOp(OpKind::AddElement, xpath, onlyFirst);
    op.value = xml;
    return add(std::move(op));
}
StateRequest& StateRequest::addElements(std::string_view xpath, std::string_view xml,
                                        bool onlyFirst) {
    Operation op = makeOp(OpKind::AddElements, xpath, onlyFirst);
    op.value = xml;
    return add(std::move(op));
}
StateRequest& StateRequest::removeElement(std::string_view xpath, bool onlyFirst) {
    return add(makeOp(OpKind::RemoveElement, xpath, onlyFirst));
}
StateRequest& StateRequest::getAttribute(std::string_view xpath, bool onlyFirst) {
    return add(makeOp(OpKind::GetAttribute, xpath, onlyFirst));
}
StateRequest& StateRequest::addAttribute(std::string_view xpath, std::string_view name,
                                         std::string_view value, bool onlyFirst) {
    Operation op = makeOp(OpKind::AddAttribute, xpath, onlyFirst);
    op.name = name;
    op.value = value;
    return add(std::move(op));
}
StateRequest& StateRequest::updateAttribute(std::string_view xpath, std::string_view value,
                                            std::vector<std::string> expected, bool onlyFirst) {
    Operation op = makeOp(OpKind::UpdateAttribute, xpath, onlyFirst);
    op.value = value;
    op.expected = std::move(expected);
    return add(std::move(op));
}
StateRequest& StateRequest::removeAttribute(std::string_view xpath, bool onlyFirst) {
    return add(makeOp(OpKind::RemoveAttribute, xpath, onlyFirst));
}
StateRequest& StateRequest::invokeScript(std::string_view name) {
    Operation op;
    op.kind = OpKind::InvokeScript;
    op.name = name;
    return add(std::move(op));
}

// ---- StateClient::Impl ----------------------------------------------------

StateClient::Impl::Impl(std::shared_ptr<StateConnection> c, ClientOptions o)
    : connection(std::move(c)), options(std::move(o)) {
    if (!validGroupName(options.group)) {
        throw Error("state client: interest group '" + options.group +
                    "' is not valid (1-64 letters, digits, '_', '-', '.')");
    }
    session = options.session;
    if (!options.offlineDirectory.empty()) openOfflineDirectory();
    if (session.empty()) session = defaultSessionName();
    auto& conn = *connection->impl_;
    if (conn.clients.count(session) != 0)
        throw Error("state client: session '" + session + "' is already open on this connection");
    conn.ensureNoticeReader(options.group);
    conn.clients[session] = this;
}

StateClient::Impl::~Impl() { connection->impl_->clients.erase(session); }

void StateClient::Impl::openOfflineDirectory() {
    const auto& dir = options.offlineDirectory;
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
        if (session.empty()) session = stored.substr(0, newline);
        try {
            epoch = std::stoull(stored.substr(newline + 1)) + 1;
        } catch (const std::exception&) {
            throw Error::atLine(file, 2, "expected the epoch number");
        }
    } else if (session.empty()) {
        session = defaultSessionName();
    }
    const std::string content = session + "\n" + std::to_string(epoch) + "\n";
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
        pending[p.id] = std::move(p);
        offlineSeq = record.seq;
    }
    if (!contents.records.empty()) {
        MARQ_LOG(Notice) << journalFile.string() << ": " << contents.records.size()
                         << " offline requests to replay";
    }
    offline = std::make_unique<JournalWriter>(journalFile, contents.validBytes, true);
}

void StateClient::Impl::journal(Pending& p) {
    if (!offline || !p.modifying || p.journaled) return;
    std::string payload;
    detail::putU64(payload, p.id);
    detail::putU32(payload, static_cast<std::uint32_t>(options.group.size()));
    payload += options.group;
    payload += p.body;
    offline->append(++offlineSeq, payload);
    p.journaled = true;
}

void StateClient::Impl::dropFromJournalIfDone() {
    if (!offline || offlineSeq == 0) return;
    for (const auto& [id, p] : pending)
        if (p.journaled) return;
    offline->reset();
    offlineSeq = 0;
}

void StateClient::Impl::transmit(Pending& p) {
    // Every id below the oldest pending one has its answer (or was given up
    // on): the server may forget them. And this one must follow the newest
    // older request still unanswered.
    const auto self = pending.find(p.id);
    const std::uint64_t after = self == pending.begin() ? 0 : std::prev(self)->first;
    connection->impl_->write(p, pending.begin()->first, after, session, options.group);
    p.sent = true;
    p.sentAt = Clock::now();
}

StateClient::Ticket StateClient::Impl::submit(Pending p) {
    p.id = nextId();
    auto& slot = pending[p.id] = std::move(p);
    if (connection->serverReachable()) {
        transmit(slot);
    } else {
        journal(slot);
    }
    return slot.id;
}

void StateClient::Impl::resendAll(bool serverRestarted) {
    if (serverRestarted) {
        // Watches are session state the new server does not have.
        for (auto& [local, w] : watches) {
            Pending p;
            p.kind = RequestKind::AddWatch;
            p.mode = static_cast<std::uint8_t>(w.mode);
            p.text = w.xpath;
            p.reRegisters = local;
            p.id = nextId();
            pending[p.id] = std::move(p);
        }
    }
    for (auto& [id, p] : pending) transmit(p);
}

void StateClient::Impl::retryOverdue(Clock::time_point now) {
    // Reliable DDS delivers what a matched server reads: a resend is for
    // a reply the server could not write, or a server that went quiet.
    // While the connection still gets replies, its requests are in a
    // busy server's queue, in order, and every resend would lengthen
    // that queue; and each resend waits twice as long as the one before.
    std::uint64_t newestOverdue = 0;
    for (const auto& [id, p] : pending) {
        if (!p.sent) continue;
        const auto quiet = now - std::max(p.sentAt, connection->impl_->lastReplyAt);
        if (quiet >= options.retry * (1 << std::min(p.resends, 4))) newestOverdue = id;
    }
    // The server applies a session's requests in the order it reads them,
    // and one only after the older one it names (`after`): a resend that
    // overtook an older unanswered request would come back unapplied. So
    // every older sent request goes again first, in id order.
    for (auto& [id, p] : pending) {
        if (!p.sent) {
            transmit(p);
        } else if (id <= newestOverdue) {
            transmit(p);
            ++p.resends;
        }
    }
}

void StateClient::Impl::applyValues(const std::string& xpath, std::uint64_t seq,
                                    std::vector<std::string> values, std::uint64_t onlyWatch) {
    ReplicaEntry& entry = replica[xpath];
    if (seq != 0 && seq < entry.seq) return;  // older than what we have
    if (seq != 0 && seq == entry.seq && entry.values == values) return;
    entry.seq = std::max(entry.seq, seq);
    entry.values = std::move(values);
    for (auto& [local, w] : watches) {
        if (w.xpath != xpath) continue;
        if (onlyWatch != 0 && w.serverId != onlyWatch) continue;
        if (onlyWatch == 0 && w.mode != WatchMode::Async) continue;
        if (w.callback) w.callback(entry.values);
    }
}

void StateClient::Impl::onReply(const marq_state_Reply& reply) {
    for (std::uint32_t i = 0; i < reply.notes._length; ++i) {
        const marq_state_Note& note = reply.notes._buffer[i];
        std::vector<std::string> values;
        for (std::uint32_t v = 0; v < note.values._length; ++v)
            values.push_back(protocol::str(note.values._buffer[v]));
        applyValues(protocol::str(note.xpath), 0, std::move(values), note.watch);
    }
    const auto it = pending.find(reply.id);
    if (it == pending.end()) return;  // a reply to a request sent twice
    if (reply.out_of_order) {
        // An older request was lost with a server that went away: all the
        // older ones go again, in order, and this one behind them.
        for (auto& [older, q] : pending) {
            if (older > reply.id) break;
            transmit(q);
        }
        return;
    }
    BatchResult result;
    try {
        result = decodeBatchResult(protocol::bytesOf(reply.body));
    } catch (const Error& e) {
        result.status = Status::InvalidArgument;
        result.results.push_back(Result::failure(Status::InvalidArgument,
                                                 std::string("undecodable reply: ") + e.what()));
    }
    Pending p = std::move(it->second);
    pending.erase(it);
    // A session's requests are answered in the order the server read them.
    // An older request sent before this one and still unanswered had its
    // reply lost (the server could not write it): send it again now.
    for (auto& [older, q] : pending) {
        if (older >= p.id) break;
        if (q.sent && q.sentAt <= p.sentAt) {
            transmit(q);
            ++q.resends;
        }
    }
    if (p.kind == RequestKind::AddWatch && result.ok()) {
        std::uint64_t local = p.reRegisters;
        if (local == 0) {
            const auto t = watchIdOfTicket.find(p.id);
            if (t != watchIdOfTicket.end()) local = t->second;
        }
        const auto w = watches.find(local);
        if (w != watches.end()) {
            w->second.serverId = reply.watch;
            if (!result.results.empty())
                applyValues(w->second.xpath, reply.seq, result.results.front().values,
                            p.reRegisters != 0 ? reply.watch : std::uint64_t{1} << 63);
        }
    }
    if (p.reRegisters == 0) done[p.id] = std::move(result);
    dropFromJournalIfDone();
}

void StateClient::Impl::onNotice(const marq_state_Notice& notice) {
    const std::string xpath = protocol::str(notice.xpath);
    bool watched = false;
    for (const auto& [local, w] : watches) watched = watched || w.xpath == xpath;
    if (!watched) return;
    std::vector<std::string> values;
    for (std::uint32_t v = 0; v < notice.values._length; ++v)
        values.push_back(protocol::str(notice.values._buffer[v]));
    applyValues(xpath, notice.seq, std::move(values), 0);
}

BatchResult StateClient::Impl::waitFor(Ticket ticket, bool forgetOnTimeout) {
    const auto deadline = Clock::now() + options.timeout;
    auto& conn = *connection;
    for (;;) {
        conn.poll();
        const auto it = done.find(ticket);
        if (it != done.end()) {
            BatchResult r = std::move(it->second);
            done.erase(it);
            return r;
        }
        if (pending.count(ticket) == 0)
            throw Error("state client: request " + std::to_string(ticket) + " is not known");
        const auto now = Clock::now();
        if (now >= deadline) {
            const auto p = pending.find(ticket);
            const bool keep = p->second.modifying && !forgetOnTimeout;
            if (!keep) pending.erase(p);
            throw Error(
                "state client: no reply from the state server within " +
                std::to_string(options.timeout.count()) + " ms (" +
                (conn.serverReachable() ? "server matched but silent"
                                        : "no server reachable on DDS domain " +
                                              std::to_string(conn.impl_->config.domain)) +
                (keep ? "); the request stays queued and is sent when the server is back" : ")"));
        }
        conn.wait(std::min(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now),
                           std::chrono::milliseconds(50)));
    }
}

// ---- StateClient ----------------------------------------------------------

StateClient::StateClient(std::shared_ptr<StateConnection> connection, ClientOptions options)
    : impl_(std::make_unique<Impl>(std::move(connection), std::move(options))) {}
StateClient::~StateClient() = default;

StateClient::Ticket StateClient::send(const StateRequest& request) {
    if (request.empty()) throw Error("state client: an empty request has nothing to send");
    Pending p;
    p.kind = RequestKind::Batch;
    p.body = encodeBatch(request.operations());
    p.modifying = std::any_of(request.operations().begin(), request.operations().end(),
                              [](const Operation& op) {
                                  return isModifying(op.kind) || op.kind == OpKind::InvokeScript;
                              });
    return impl_->submit(std::move(p));
}

std::optional<BatchResult> StateClient::receive(Ticket ticket) {
    const auto it = impl_->done.find(ticket);
    if (it == impl_->done.end()) return std::nullopt;
    BatchResult r = std::move(it->second);
    impl_->done.erase(it);
    return r;
}

BatchResult StateClient::wait(Ticket ticket) { return impl_->waitFor(ticket, false); }

std::vector<Completion> StateClient::takeCompletions() {
    std::vector<Completion> out;
    for (auto& [id, result] : impl_->done) out.push_back(Completion{id, std::move(result)});
    impl_->done.clear();
    return out;
}

Result StateClient::apply(Operation op) {
    StateRequest request;
    request.add(std::move(op));
    BatchResult b = apply(request);
    if (b.results.empty()) return Result::failure(b.status, "the server returned no result");
    return std::move(b.results.back());
}

Result StateClient::getElement(std::string_view xpath, bool onlyFirst) {
    return apply(makeOp(OpKind::GetElement, xpath, onlyFirst));
}
Result StateClient::getElementExists(std::string_view xpath) {
    return apply(makeOp(OpKind::GetElementExists, xpath, false));
}
Result StateClient::addElement(std::string_view xpath, std::string_view xml, bool onlyFirst) {
    return apply(StateRequest().addElement(xpath, xml, onlyFirst).operations().front());
}
Result StateClient::addElements(std::string_view xpath, std::string_view xml, bool onlyFirst) {
    return apply(StateRequest().addElements(xpath, xml, onlyFirst).operations().front());
}
Result StateClient::removeElement(std::string_view xpath, bool onlyFirst) {
    return apply(makeOp(OpKind::RemoveElement, xpath, onlyFirst));
}
Result StateClient::getAttribute(std::string_view xpath, bool onlyFirst) {
    return apply(makeOp(OpKind::GetAttribute, xpath, onlyFirst));
}
Result StateClient::addAttribute(std::string_view xpath, std::string_view name,
                                 std::string_view value, bool onlyFirst) {
    return apply(StateRequest().addAttribute(xpath, name, value, onlyFirst).operations().front());
}
Result StateClient::updateAttribute(std::string_view xpath, std::string_view value,
                                    std::vector<std::string> expected, bool onlyFirst) {
    return apply(StateRequest()
                     .updateAttribute(xpath, value, std::move(expected), onlyFirst)
                     .operations()
                     .front());
}
Result StateClient::removeAttribute(std::string_view xpath, bool onlyFirst) {
    return apply(makeOp(OpKind::RemoveAttribute, xpath, onlyFirst));
}
Result StateClient::invokeScript(std::string_view name) {
    return apply(StateRequest().invokeScript(name).operations().front());
}

Result StateClient::registerScript(std::string_view xml) {
    Pending p;
    p.kind = RequestKind::RegisterScript;
    p.text = xml;
    BatchResult b = impl_->waitFor(impl_->submit(std::move(p)), true);
    return b.results.empty() ? Result::failure(b.status, "no result") : std::move(b.results.back());
}

void StateClient::ping() {
    Pending p;
    p.kind = RequestKind::Ping;
    impl_->waitFor(impl_->submit(std::move(p)), true);
}

std::uint64_t StateClient::watch(std::string_view xpath, WatchMode mode, WatchCallback callback) {
    const std::uint64_t local = impl_->nextLocalWatch++;
    impl_->watches[local] = LocalWatch{std::string(xpath), mode, std::move(callback), 0};
    Pending p;
    p.kind = RequestKind::AddWatch;
    p.mode = static_cast<std::uint8_t>(mode);
    p.text = xpath;
    const Ticket ticket = impl_->submit(std::move(p));
    impl_->watchIdOfTicket[ticket] = local;
    BatchResult b;
    try {
        b = impl_->waitFor(ticket, true);
    } catch (const Error&) {
        impl_->watches.erase(local);
        impl_->watchIdOfTicket.erase(ticket);
        throw;
    }
    impl_->watchIdOfTicket.erase(ticket);
    if (!b.ok()) {
        impl_->watches.erase(local);
        throw Error(
            "state client: watch " + std::string(xpath) + ": " +
            (b.results.empty() ? std::string(statusName(b.status)) : b.results.back().message));
    }
    if (mode == WatchMode::Async) {
        // Wait until the group's notice writer is matched: a change made
        // before that would reach us only as the latest state, not as a change.
        auto& conn = *impl_->connection->impl_;
        const auto& reader = conn.noticeReaders.at(impl_->options.group).reader;
        const auto deadline = Clock::now() + impl_->options.timeout;
        while (reader.matchedWriters() == 0 && Clock::now() < deadline)
            conn.waitset.wait(std::chrono::milliseconds(2));
        if (reader.matchedWriters() == 0) {
            MARQ_LOG(Warning) << "state client: no notice writer for group " << impl_->options.group
                              << " matched yet; early changes may arrive coalesced";
        }
    }
    return local;
}

void StateClient::unwatch(std::uint64_t watch) {
    const auto it = impl_->watches.find(watch);
    if (it == impl_->watches.end()) return;
    const std::uint64_t serverId = it->second.serverId;
    impl_->watches.erase(it);
    if (serverId == 0) return;
    Pending p;
    p.kind = RequestKind::RemoveWatch;
    p.watch = serverId;
    impl_->waitFor(impl_->submit(std::move(p)), true);
}

std::optional<std::vector<std::string>> StateClient::replica(std::string_view xpath) const {
    const auto it = impl_->replica.find(xpath);
    if (it == impl_->replica.end()) return std::nullopt;
    return it->second.values;
}

std::size_t StateClient::pending() const { return impl_->pending.size(); }
const std::string& StateClient::session() const { return impl_->session; }
const std::string& StateClient::group() const { return impl_->options.group; }
StateConnection& StateClient::connection() { return *impl_->connection; }

}  // namespace marq::net
