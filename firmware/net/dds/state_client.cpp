#include "marq/net/state_client.h"

#include <unistd.h>

#include <algorithm>
#include <random>
#include <set>
#include <utility>

#include "device_identity.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/net/wire.h"
#include "state_protocol.h"

// The DDS adapter of the request session: StateConnection is the
// RequestOutbox of the sessions on one participant and turns the IDL
// samples into plain messages (request_messages.h) both ways; StateClient
// blocks on its RequestSession. No rule of the request protocol lives here.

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

std::vector<std::string> stringsOf(const dds_sequence_string& seq) {
    std::vector<std::string> out;
    out.reserve(seq._length);
    for (std::uint32_t v = 0; v < seq._length; ++v) out.push_back(protocol::str(seq._buffer[v]));
    return out;
}

ReplyMessage replyOf(const marq_state_Reply& reply) {
    ReplyMessage m;
    m.session = protocol::str(reply.session);
    m.id = reply.id;
    m.watch = reply.watch;
    m.seq = reply.seq;
    m.outOfOrder = reply.out_of_order;
    m.body = std::string(protocol::bytesOf(reply.body));
    m.notes.reserve(reply.notes._length);
    for (std::uint32_t i = 0; i < reply.notes._length; ++i) {
        const marq_state_Note& note = reply.notes._buffer[i];
        m.notes.push_back(NoteMessage{note.watch, protocol::str(note.group),
                                      protocol::str(note.xpath), stringsOf(note.values)});
    }
    return m;
}

}  // namespace

struct StateConnection::Impl final : RequestOutbox {
    explicit Impl(const TransportConfig& c)
        : config(c),
          id(randomHex(16)),
          device(localDevice(config)),
          replyPartition(protocol::replyPartition(device, id)),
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
          requestPublisher(dds::createPublisher(
              participant, dds::Qos().partitions({protocol::devicePartition(device)}))),
          requests(requestPublisher.get(), requestTopic, protocol::requestQos()),
          replySubscriber(
              dds::createSubscriber(participant, dds::Qos().partitions({replyPartition}))),
          replies(replySubscriber.get(), replyTopic, protocol::replyReaderQos()),
          waitset(participant) {
        waitset.attachReader(replies.get(), 1);
    }

    bool reachable() const override { return requests.matchedReaders() > 0; }

    /// Queues one request; written at once unless a Batch holds the connection.
    void send(const RequestMessage& m) override {
        const std::size_t bytes = m.session.size() + m.group.size() + m.text.size() + m.body.size();
        if (!outbox.empty() && outboxBytes + bytes > protocol::kMaxBatchBytes) flush();
        outbox.push_back(Outbound{std::string(m.session), std::string(m.group), std::string(m.text),
                                  std::string(m.body), m.id, m.answeredBelow, m.after, m.watch,
                                  static_cast<std::uint8_t>(m.kind), m.mode});
        outboxBytes += bytes;
        if (holds == 0 || outbox.size() >= protocol::kMaxBatchRequests) flush();
    }

    void ensureNoticeReader(const std::string& group);
    void flush();
    std::set<dds_instance_handle_t> matchedServers() const;
    void poll();
    void pollHeld();
    void takeReplies();
    void takeNotices();

    TransportConfig config;
    std::string id;
    /// The device this connection writes as (device_identity.h): with
    /// security on, its certificate's subject, which owns its sessions.
    std::string device;
    std::string replyPartition;
    dds::Participant participant;
    dds::Entity requestTopic, replyTopic, noticeTopic;
    dds::Entity requestPublisher;
    dds::Writer<marq_state_RequestBatch> requests;
    dds::Entity replySubscriber;
    dds::Reader<marq_state_ReplyBatch> replies;
    std::map<std::string, NoticeReader> noticeReaders;
    dds::WaitSet waitset;
    std::map<std::string, RequestSession*, std::less<>> sessions;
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

void StateConnection::Impl::ensureNoticeReader(const std::string& group) {
    if (noticeReaders.count(group) != 0) return;
    NoticeReader nr;
    nr.subscriber = dds::createSubscriber(participant,
                                          dds::Qos().partitions({protocol::groupPartition(group)}));
    nr.reader = dds::Reader<marq_state_Notice>(nr.subscriber.get(), noticeTopic,
                                               protocol::noticeReaderQos());
    waitset.attachReader(nr.reader.get(), 2);
    noticeReaders.emplace(group, std::move(nr));
}

/// Writes everything queued as one sample, in order.
void StateConnection::Impl::flush() {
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
        for (const Outbound& o : outbox) {
            const auto s = sessions.find(o.session);
            if (s != sessions.end()) s->second->markUnsent(o.id);
        }
    }
    outbox.clear();
    outboxBytes = 0;
}

/// Which server instances are matched: a new one means a restart (or a
/// second server), and session state (watches) must be registered again.
std::set<dds_instance_handle_t> StateConnection::Impl::matchedServers() const {
    dds_instance_handle_t handles[16];
    const dds_return_t n = dds_get_matched_subscriptions(requests.get(), handles, 16);
    std::set<dds_instance_handle_t> out;
    for (dds_return_t i = 0; i < std::min<dds_return_t>(n, 16); ++i) out.insert(handles[i]);
    return out;
}

void StateConnection::Impl::poll() {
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

void StateConnection::Impl::pollHeld() {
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
            for (auto& [name, session] : sessions) session->serverAppeared(restarted);
        }
    }
    takeReplies();
    takeNotices();
    // Retries are due after a second or so; checking every 50 ms keeps a
    // poll cheap with hundreds of sessions on one connection.
    const auto now = Clock::now();
    if (now - lastRetryCheck >= std::chrono::milliseconds(50) && requests.matchedReaders() > 0) {
        lastRetryCheck = now;
        for (auto& [name, session] : sessions) session->retryOverdue(lastReplyAt);
    }
}

void StateConnection::Impl::takeReplies() {
    // Drain everything: a backlog left behind would delay the reply a
    // blocking call waits for.
    while (replies.take(
               [&](const marq_state_ReplyBatch& batch, const dds_sample_info_t&) {
                   lastReplyAt = Clock::now();
                   for (std::uint32_t i = 0; i < batch.replies._length; ++i) {
                       const marq_state_Reply& reply = batch.replies._buffer[i];
                       const auto it = sessions.find(protocol::str(reply.session));
                       if (it != sessions.end()) it->second->onReply(replyOf(reply));
                   }
               },
               8) > 0) {
    }
}

void StateConnection::Impl::takeNotices() {
    for (auto& entry : noticeReaders) {
        const std::string& group = entry.first;  // captured below: not a structured binding
        while (entry.second.reader.take([&](const marq_state_Notice& notice,
                                            const dds_sample_info_t&) {
            const NoticeMessage m{protocol::str(notice.group), protocol::str(notice.xpath),
                                  notice.seq, stringsOf(notice.values)};
            for (auto& [name, session] : sessions)
                if (session->group() == group) session->onNotice(m);
        }) > 0) {
        }
    }
}

// ---- StateConnection ------------------------------------------------------

StateConnection::StateConnection(const TransportConfig& config)
    : impl_(std::make_unique<Impl>(config)) {}
StateConnection::~StateConnection() = default;
bool StateConnection::serverReachable() const { return impl_->reachable(); }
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

RequestOutbox& StateConnection::outbox() { return *impl_; }

void StateConnection::attach(RequestSession& session) {
    if (impl_->sessions.count(session.name()) != 0)
        throw Error("state client: session '" + session.name() +
                    "' is already open on this connection");
    impl_->ensureNoticeReader(session.group());
    impl_->sessions[session.name()] = &session;
}

void StateConnection::detach(const RequestSession& session) {
    const auto it = impl_->sessions.find(session.name());
    if (it != impl_->sessions.end() && it->second == &session) impl_->sessions.erase(it);
}

bool StateConnection::waitForNoticeWriter(const std::string& group,
                                          std::chrono::milliseconds timeout) {
    const auto& reader = impl_->noticeReaders.at(group).reader;
    const auto deadline = Clock::now() + timeout;
    while (reader.matchedWriters() == 0 && Clock::now() < deadline)
        impl_->waitset.wait(std::chrono::milliseconds(2));
    return reader.matchedWriters() != 0;
}

int StateConnection::domain() const { return impl_->config.domain; }
std::string StateConnection::sessionOwner() const {
    return impl_->config.security.enabled ? impl_->device : std::string();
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

namespace {
SessionOptions sessionOptionsOf(const ClientOptions& o, const std::string& owner) {
    return SessionOptions{o.session, o.group, o.offlineDirectory, o.retry, owner};
}
}  // namespace

struct StateClient::Impl {
    Impl(std::shared_ptr<StateConnection> c, ClientOptions o)
        : connection(std::move(c)),
          options(std::move(o)),
          session(connection->outbox(), sessionOptionsOf(options, connection->sessionOwner())) {
        connection->attach(session);
    }
    ~Impl() { connection->detach(session); }
    Impl(const Impl&) = delete;
    Impl& operator=(const Impl&) = delete;

    BatchResult waitFor(Ticket ticket, bool forgetOnTimeout);

    std::shared_ptr<StateConnection> connection;
    ClientOptions options;
    RequestSession session;
};

BatchResult StateClient::Impl::waitFor(Ticket ticket, bool forgetOnTimeout) {
    const auto deadline = Clock::now() + options.timeout;
    auto& conn = *connection;
    for (;;) {
        conn.poll();
        if (std::optional<BatchResult> r = session.takeResult(ticket)) return std::move(*r);
        if (!session.isPending(ticket))
            throw Error("state client: request " + std::to_string(ticket) + " is not known");
        const auto now = Clock::now();
        if (now >= deadline) {
            const bool keep = session.abandon(ticket, !forgetOnTimeout);
            throw Error(
                "state client: no reply from the state server within " +
                std::to_string(options.timeout.count()) + " ms (" +
                (conn.serverReachable()
                     ? "server matched but silent"
                     : "no server reachable on DDS domain " + std::to_string(conn.domain())) +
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
    const bool modifying = std::any_of(
        request.operations().begin(), request.operations().end(), [](const Operation& op) {
            return isModifying(op.kind) || op.kind == OpKind::InvokeScript;
        });
    return impl_->session.submitBatch(encodeBatch(request.operations()), modifying);
}

std::optional<BatchResult> StateClient::receive(Ticket ticket) {
    return impl_->session.takeResult(ticket);
}

BatchResult StateClient::wait(Ticket ticket) { return impl_->waitFor(ticket, false); }

std::vector<Completion> StateClient::takeCompletions() { return impl_->session.takeCompletions(); }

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
    BatchResult b = impl_->waitFor(impl_->session.submitScript(xml), true);
    return b.results.empty() ? Result::failure(b.status, "no result") : std::move(b.results.back());
}

void StateClient::ping() { impl_->waitFor(impl_->session.submitPing(), true); }

std::uint64_t StateClient::watch(std::string_view xpath, WatchMode mode, WatchCallback callback) {
    std::uint64_t local = 0;
    const Ticket ticket = impl_->session.submitWatch(xpath, mode, std::move(callback), local);
    BatchResult b;
    try {
        b = impl_->waitFor(ticket, true);
    } catch (const Error&) {
        impl_->session.dropWatch(local);
        throw;
    }
    if (!b.ok()) {
        impl_->session.dropWatch(local);
        throw Error(
            "state client: watch " + std::string(xpath) + ": " +
            (b.results.empty() ? std::string(statusName(b.status)) : b.results.back().message));
    }
    // Wait until the group's notice writer is matched: a change made before
    // that would reach us only as the latest state, not as a change.
    if (mode == WatchMode::Async &&
        !impl_->connection->waitForNoticeWriter(impl_->options.group, impl_->options.timeout)) {
        MARQ_LOG(Warning) << "state client: no notice writer for group " << impl_->options.group
                          << " matched yet; early changes may arrive coalesced";
    }
    return local;
}

void StateClient::unwatch(std::uint64_t watch) {
    if (const std::optional<Ticket> ticket = impl_->session.submitUnwatch(watch))
        impl_->waitFor(*ticket, true);
}

std::optional<std::vector<std::string>> StateClient::replica(std::string_view xpath) const {
    return impl_->session.replica(xpath);
}

std::size_t StateClient::pending() const { return impl_->session.pendingCount(); }
const std::string& StateClient::session() const { return impl_->session.name(); }
const std::string& StateClient::group() const { return impl_->options.group; }
StateConnection& StateClient::connection() { return *impl_->connection; }

}  // namespace marq::net
