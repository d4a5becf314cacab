#include "marq/net/state_server.h"

#include <algorithm>
#include <deque>
#include <map>
#include <utility>
#include <vector>

#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/net/request_ledger.h"
#include "marq/net/wire.h"
#include "state_protocol.h"
#include "yaml_reader.h"

namespace marq::net {
namespace {

using protocol::RequestKind;

struct Incoming {
    std::string session, replyTo, group, text, body;
    std::uint64_t id = 0, watch = 0, answeredBelow = 0, after = 0;
    std::uint8_t kind = 0, mode = 0;
};

struct Outgoing {
    std::string session, replyTo;
    std::uint64_t id = 0, watch = 0;
    std::string body;  // encoded BatchResult
    bool outOfOrder = false;
};

struct NoteData {
    std::uint64_t watch = 0;
    std::string group, xpath;
    std::vector<std::string> values;
};

struct Session {
    /// Requests handled by this server instance (reads included; the store
    /// knows the journaled ones across restarts).
    RequestLedger handled;
    std::deque<Outgoing> cache;  // recent replies, oldest first
    std::vector<NoteData> notes;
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

struct NoticeData {
    std::string group, xpath;
    std::uint64_t seq = 0;
    std::vector<std::string> values;
};

bool validSession(std::string_view s) { return !s.empty() && s.size() <= 128; }

bool validReplyTo(std::string_view p) {
    constexpr std::string_view kPrefix = "marq.r.";
    return p.size() > kPrefix.size() && p.size() <= 128 && p.substr(0, kPrefix.size()) == kPrefix &&
           protocol::validGroupName(p.substr(kPrefix.size()));
}

BatchResult single(Result r);

/// A result too large for one message (a query selecting thousands of
/// nodes) becomes an error the client can act on; the change, if any, stands.
std::string encodeReply(const BatchResult& result) {
    try {
        return encodeBatchResult(result);
    } catch (const Error& e) {
        BatchResult tooLarge;
        tooLarge.status = Status::InvalidArgument;
        tooLarge.failedIndex = result.results.empty() ? 0 : result.results.size() - 1;
        tooLarge.results.push_back(Result::failure(
            Status::InvalidArgument, std::string("the result does not fit in one reply (") +
                                         e.what() +
                                         "); select fewer nodes, e.g. with [position() <= 1000]"));
        return encodeBatchResult(tooLarge);
    }
}

BatchResult single(Result r) {
    BatchResult b;
    b.status = r.status;
    b.failedIndex = r.ok() ? 1 : 0;
    b.results.push_back(std::move(r));
    return b;
}

BatchResult invalid(const std::string& message) {
    return single(Result::failure(Status::InvalidArgument, message));
}

std::vector<std::string> currentSelection(const StateDocument& doc, const std::string& xpath) {
    pugi::xpath_query query;
    if (!compileXPath(xpath, query).ok()) return {};
    pugi::xpath_node_set set = query.evaluate_node_set(doc.dom());
    set.sort();
    std::vector<std::string> values;
    for (const auto& n : set)
        values.push_back(n.attribute() ? std::string(n.attribute().value()) : nodeXml(n.node()));
    return values;
}

}  // namespace

StateServerConfig loadStateServerConfig(const std::filesystem::path& yamlFile,
                                        std::filesystem::path* initialDocument) {
    const detail::YamlReader r(yamlFile);
    const YAML::Node root = r.load();
    StateServerConfig config;
    if (!root || root.IsNull()) return config;
    r.onlyKeys(root, "the configuration", {"dds", "state", "log_level"});
    config.transport = detail::parseTransport(r, root["dds"]);
    if (const YAML::Node state = root["state"]) {
        r.onlyKeys(state, "state",
                   {"directory", "snapshot_every", "initial", "max_group", "session_idle_s"});
        if (state["session_idle_s"])
            config.store.sessionIdle = std::chrono::seconds(
                r.integer(state["session_idle_s"], "state.session_idle_s", 0, 10LL * 365 * 86400));
        if (state["directory"])
            config.store.directory = r.path(state["directory"], "state.directory");
        if (state["snapshot_every"])
            config.store.snapshotEvery = static_cast<std::uint64_t>(
                r.integer(state["snapshot_every"], "state.snapshot_every", 0, 100000000));
        if (state["max_group"])
            config.maxGroup = static_cast<std::size_t>(
                r.integer(state["max_group"], "state.max_group", 1, 65536));
        if (state["initial"] && initialDocument)
            *initialDocument = r.path(state["initial"], "state.initial");
    }
    return config;
}

struct StateServer::Impl {
    explicit Impl(StateServerConfig c)
        : config(std::move(c)),
          store(config.store),
          participant(
              dds::Domain::acquire(config.transport.domain, cycloneConfigXml(config.transport)),
              dds::Qos().lease(config.transport.lease)),
          requestTopic(dds::createTopic(participant, marq_state_RequestBatch_desc,
                                        protocol::requestTopic(config.transport.topicPrefix),
                                        protocol::requestQos())),
          replyTopic(dds::createTopic(participant, marq_state_ReplyBatch_desc,
                                      protocol::replyTopic(config.transport.topicPrefix),
                                      protocol::replyWriterQos())),
          noticeTopic(dds::createTopic(participant, marq_state_Notice_desc,
                                       protocol::noticeTopic(config.transport.topicPrefix),
                                       protocol::noticeWriterQos())),
          requests(participant.get(), requestTopic, protocol::requestQos()),
          waker(participant),
          waitset(participant) {
        waitset.attachReader(requests.get(), 1);
        waitset.attachCondition(waker.get(), 2);
    }

    dds::Writer<marq_state_ReplyBatch>& replyWriter(const std::string& partition) {
        auto it = replyWriters.find(partition);
        if (it != replyWriters.end()) return it->second.writer;
        PartitionWriter<marq_state_ReplyBatch> pw;
        pw.publisher = dds::createPublisher(participant, dds::Qos().partitions({partition}));
        pw.writer = dds::Writer<marq_state_ReplyBatch>(pw.publisher.get(), replyTopic,
                                                       protocol::replyWriterQos());
        return replyWriters.emplace(partition, std::move(pw)).first->second.writer;
    }

    dds::Writer<marq_state_Notice>& noticeWriter(const std::string& group) {
        auto it = noticeWriters.find(group);
        if (it != noticeWriters.end()) return it->second.writer;
        PartitionWriter<marq_state_Notice> pw;
        pw.publisher = dds::createPublisher(
            participant, dds::Qos().partitions({protocol::groupPartition(group)}));
        pw.writer = dds::Writer<marq_state_Notice>(pw.publisher.get(), noticeTopic,
                                                   protocol::noticeWriterQos());
        return noticeWriters.emplace(group, std::move(pw)).first->second.writer;
    }

    BatchResult handle(const Incoming& in, Session& session, std::uint64_t& watchOut) {
        switch (static_cast<RequestKind>(in.kind)) {
            case RequestKind::Batch: {
                std::vector<Operation> ops;
                try {
                    ops = decodeBatch(in.body);
                } catch (const Error& e) {
                    return invalid(e.what());
                }
                if (ops.empty()) return invalid("empty batch: send at least one operation");
                const RequestTag tag{in.session, in.id, 0, in.answeredBelow};
                return store.applyBatch(ops, in.group, &tag);
            }
            case RequestKind::RegisterScript: {
                if (in.text.size() > kMaxMessageBytes)
                    return invalid("script of " + std::to_string(in.text.size()) +
                                   " bytes, at most " + std::to_string(kMaxMessageBytes));
                const RequestTag tag{in.session, in.id, 0, in.answeredBelow};
                return single(store.registerScript(in.text, &tag));
            }
            case RequestKind::AddWatch: {
                const auto key = std::make_pair(in.group, in.text);
                auto found = byKey.find(key);
                if (found == byKey.end()) {
                    WatchId id = 0;
                    Result r = store.addWatch(in.group, in.text, id);
                    if (!r.ok()) return single(std::move(r));
                    entries[id] = WatchEntry{in.group, in.text, {}};
                    found = byKey.emplace(key, id).first;
                }
                // The group's notice writer exists before the watcher hears
                // back, so it can match it before the first change: a
                // keep-last-1 sample written before the match would be
                // overwritten by the next one.
                if (in.mode == 0) noticeWriter(in.group);
                // The same watch asked for again by its session (a device
                // restarted with its session kept) is the same subscription.
                auto& subscribers = entries[found->second].subscribers;
                const auto again =
                    std::find_if(subscribers.begin(), subscribers.end(), [&](const auto& e) {
                        return e.second.session == in.session && e.second.sync == (in.mode == 1);
                    });
                std::uint64_t sub = 0;
                if (again != subscribers.end()) {
                    sub = again->first;
                } else {
                    sub = nextSubscriber++;
                    subscribers[sub] = Subscriber{in.session, in.mode == 1};
                    subscriptions[sub] = found->second;
                    ++session.watches;
                }
                watchOut = sub;
                Result r;
                r.values = currentSelection(store.document(), in.text);
                return single(std::move(r));
            }
            case RequestKind::RemoveWatch: {
                const auto sub = subscriptions.find(in.watch);
                if (sub == subscriptions.end() ||
                    entries[sub->second].subscribers[in.watch].session != in.session) {
                    return single(Result::failure(
                        Status::NoMatch,
                        "session " + in.session + " has no watch " + std::to_string(in.watch)));
                }
                WatchEntry& entry = entries[sub->second];
                entry.subscribers.erase(in.watch);
                if (entry.subscribers.empty()) {
                    store.removeWatch(sub->second);
                    byKey.erase({entry.group, entry.xpath});
                    entries.erase(sub->second);
                }
                subscriptions.erase(sub);
                --session.watches;
                std::erase_if(session.notes,
                              [&](const NoteData& n) { return n.watch == in.watch; });
                return single(Result{});
            }
            case RequestKind::Ping: return single(Result{});
        }
        return invalid("unknown request kind " + std::to_string(in.kind));
    }

    void collectNotifications() {
        for (Notification& n : store.takeNotifications()) {
            const auto entry = entries.find(n.watch);
            if (entry == entries.end()) continue;
            bool async = false;
            for (const auto& subscription : entry->second.subscribers) {
                const std::uint64_t sub = subscription.first;
                const Subscriber& subscriber = subscription.second;
                if (!subscriber.sync) {
                    async = true;
                    continue;
                }
                auto& notes = sessions[subscriber.session].notes;
                // Only the latest state matters: a newer note replaces an older one.
                const auto old = std::find_if(notes.begin(), notes.end(),
                                              [&](const NoteData& d) { return d.watch == sub; });
                NoteData note{sub, n.group, n.xpath, n.values};
                if (old != notes.end()) {
                    *old = std::move(note);
                } else {
                    notes.push_back(std::move(note));
                }
                ++stats.notes;
            }
            // One notice per change, in order: a group commit holding two
            // changes of one watched path publishes both.
            if (async)
                notices.push_back(
                    NoticeData{n.group, n.xpath, store.sequence(), std::move(n.values)});
        }
    }

    /// One sample per connection for all of a group's replies to it.
    void sendReplies(const std::string& partition, const std::vector<const Outgoing*>& outs,
                     std::vector<std::vector<NoteData>*>& notesOf) {
        std::vector<marq_state_Reply> raw(outs.size());
        std::vector<std::vector<marq_state_Note>> notes(outs.size());
        std::vector<std::vector<char*>> values;
        for (std::size_t r = 0; r < outs.size(); ++r) {
            const Outgoing& out = *outs[r];
            marq_state_Reply& reply = raw[r];
            reply.session = protocol::cstr(out.session);
            reply.id = out.id;
            reply.watch = out.watch;
            reply.seq = store.sequence();
            reply.out_of_order = out.outOfOrder;
            reply.body = protocol::octetsOf(out.body);
            if (notesOf[r] != nullptr) {
                for (const NoteData& n : *notesOf[r]) {
                    std::vector<char*>& v = values.emplace_back();
                    for (const auto& value : n.values) v.push_back(protocol::cstr(value));
                    marq_state_Note note{};
                    note.watch = n.watch;
                    note.group = protocol::cstr(n.group);
                    note.xpath = protocol::cstr(n.xpath);
                    note.values._length = note.values._maximum = static_cast<uint32_t>(v.size());
                    note.values._buffer = v.data();
                    note.values._release = false;
                    notes[r].push_back(note);
                }
            }
            reply.notes._length = reply.notes._maximum = static_cast<uint32_t>(notes[r].size());
            reply.notes._buffer = notes[r].data();
            reply.notes._release = false;
        }
        marq_state_ReplyBatch sample{};
        sample.connection = protocol::cstr(partition);
        sample.replies._length = sample.replies._maximum = static_cast<uint32_t>(raw.size());
        sample.replies._buffer = raw.data();
        sample.replies._release = false;
        try {
            replyWriter(partition).write(sample);
        } catch (const Error& e) {
            // A reader that does not acknowledge (a stalled or vanished
            // device) must not stop the server; the client sends again and
            // gets the cached reply.
            stats.dropped += outs.size();
            MARQ_LOG(Debug) << "replies to " << partition << " not sent: " << e.what();
        }
    }

    void publishNotices() {
        for (const NoticeData& n : notices) {
            std::vector<char*> values;
            for (const auto& v : n.values) values.push_back(protocol::cstr(v));
            marq_state_Notice notice{};
            notice.group = protocol::cstr(n.group);
            notice.xpath = protocol::cstr(n.xpath);
            notice.seq = n.seq;
            notice.values._length = notice.values._maximum = static_cast<uint32_t>(values.size());
            notice.values._buffer = values.data();
            notice.values._release = false;
            try {
                noticeWriter(n.group).write(notice);
                ++stats.notices;
            } catch (const Error& e) {
                ++stats.dropped;
                MARQ_LOG(Debug) << "notice for " << n.xpath << " not sent: " << e.what();
            }
        }
        notices.clear();
    }

    /// Bounds the session table: a session idle for `sessionIdle` is
    /// forgotten here and in the store (which decides the same way after a
    /// restart); its cached replies go after a few minutes already.
    void expireSessions(std::chrono::steady_clock::time_point now) {
        if (now - lastSweep < std::chrono::seconds(1)) return;
        lastSweep = now;
        stats.expired += store.expireIdleSessions();
        const auto idle = config.store.sessionIdle;
        const auto cacheIdle = idle.count() > 0
                                   ? std::min<std::chrono::steady_clock::duration>(idle, kCacheIdle)
                                   : kCacheIdle;
        for (auto it = sessions.begin(); it != sessions.end();) {
            Session& session = it->second;
            const auto quiet = now - session.lastSeen;
            if (quiet >= cacheIdle) session.cache.clear();
            if (idle.count() > 0 && quiet >= idle && session.watches == 0 &&
                session.notes.empty()) {
                it = sessions.erase(it);
                ++stats.expired;
            } else {
                ++it;
            }
        }
        stats.sessions = sessions.size();
    }

    std::size_t serveOnce(std::chrono::milliseconds timeout) {
        expireSessions(std::chrono::steady_clock::now());
        if (pendingTake == 0) waitset.wait(timeout);
        waker.clear();
        std::vector<Incoming> batch;
        pendingTake = 0;
        // Whole samples: a connection's batch is never split across groups.
        while (batch.size() < config.maxGroup) {
            const int n = requests.take(
                [&](const marq_state_RequestBatch& sample, const dds_sample_info_t& info) {
                    const std::uint64_t waited = static_cast<std::uint64_t>(
                        std::max<dds_time_t>(0, dds_time() - info.source_timestamp) / 1000);
                    ++stats.samples;
                    stats.waitSumUs += waited;
                    stats.waitMaxUs = std::max(stats.waitMaxUs, waited);
                    const std::string replyTo = protocol::str(sample.reply_to);
                    for (std::uint32_t i = 0; i < sample.requests._length; ++i) {
                        const marq_state_Request& r = sample.requests._buffer[i];
                        Incoming in;
                        in.session = protocol::str(r.session);
                        in.replyTo = replyTo;
                        in.group = protocol::str(r.group);
                        in.text = protocol::str(r.text);
                        in.body = std::string(protocol::bytesOf(r.body));
                        in.id = r.id;
                        in.answeredBelow = r.answered_below;
                        in.after = r.after;
                        in.watch = r.watch;
                        in.kind = r.kind;
                        in.mode = r.mode;
                        batch.push_back(std::move(in));
                    }
                },
                8);
            if (n <= 0) break;
        }
        if (batch.size() >= config.maxGroup) pendingTake = 1;  // more may be waiting
        if (batch.empty()) return 0;
        stats.requests += batch.size();

        std::vector<Outgoing> replies;
        replies.reserve(batch.size());
        const auto applyStart = std::chrono::steady_clock::now();
        const auto groupStart = applyStart;
        store.deferSync(true);
        for (const Incoming& in : batch) {
            if (!validSession(in.session) || !validReplyTo(in.replyTo)) {
                ++stats.rejected;
                MARQ_LOG(Warning) << "dropped a request without a valid session or reply partition";
                continue;
            }
            Session& session = sessions[in.session];
            session.lastSeen = groupStart;
            Outgoing out{in.session, in.replyTo, in.id, 0, {}};
            // A floor above the request itself is nonsense; it cannot settle the request.
            session.handled.raiseFloor(std::min(in.answeredBelow, in.id));
            if (session.handled.contains(in.id) || store.isSettled(in.session, in.id)) {
                ++stats.duplicates;
                const auto cached = std::find_if(session.cache.begin(), session.cache.end(),
                                                 [&](const Outgoing& o) { return o.id == in.id; });
                if (cached != session.cache.end()) {
                    out = *cached;
                    out.replyTo = in.replyTo;
                } else {
                    Result r;
                    r.message = "request " + std::to_string(in.id) + " of session " + in.session +
                                " was handled before; its results are no longer kept";
                    out.body = encodeBatchResult(single(std::move(r)));
                }
                replies.push_back(std::move(out));
                continue;
            }
            if (in.after != 0 && in.after < in.id && !session.handled.contains(in.after) &&
                !store.isSettled(in.session, in.after)) {
                ++stats.outOfOrder;
                out.outOfOrder = true;
                replies.push_back(std::move(out));
                continue;
            }
            if (!session.handled.add(in.id)) {
                MARQ_LOG(Warning) << "session " << in.session << " has more than "
                                  << RequestLedger::kMaxIds
                                  << " unanswered requests; the oldest is taken for answered";
            }
            BatchResult result;
            if (in.id == 0) {
                result = invalid("request id 0 is not valid (ids start at 1)");
            } else if (in.kind >= protocol::kRequestKindCount) {
                result = invalid("unknown request kind " + std::to_string(in.kind));
            } else if (!protocol::validGroupName(in.group)) {
                result = invalid("interest group '" + in.group.substr(0, 80) +
                                 "' is not valid (1-64 letters, digits, '_', '-', '.')");
            } else {
                result = handle(in, session, out.watch);
            }
            if (result.status == Status::InvalidArgument) ++stats.rejected;
            collectNotifications();
            out.body = encodeReply(result);
            session.cache.push_back(out);
            if (session.cache.size() > config.replyCache) session.cache.pop_front();
            replies.push_back(std::move(out));
        }
        // Nothing is acknowledged, and nobody is notified, before it is durable.
        const auto commitStart = std::chrono::steady_clock::now();
        store.commit();
        const auto sendStart = std::chrono::steady_clock::now();
        store.deferSync(false);
        ++stats.groups;
        publishNotices();
        // The notes ride on the last reply of their session in this group.
        std::map<std::string, std::size_t> lastOfSession;
        for (std::size_t i = 0; i < replies.size(); ++i) lastOfSession[replies[i].session] = i;
        std::map<std::string,
                 std::pair<std::vector<const Outgoing*>, std::vector<std::vector<NoteData>*>>>
            byPartition;
        for (std::size_t i = 0; i < replies.size(); ++i) {
            auto& [outs, notes] = byPartition[replies[i].replyTo];
            const bool last = lastOfSession[replies[i].session] == i;
            const auto s = sessions.find(replies[i].session);
            outs.push_back(&replies[i]);
            notes.push_back(last && s != sessions.end() ? &s->second.notes : nullptr);
        }
        for (auto& [partition, entry] : byPartition)
            sendReplies(partition, entry.first, entry.second);
        const auto sendEnd = std::chrono::steady_clock::now();
        const auto us = [](auto d) {
            return static_cast<std::uint64_t>(
                std::chrono::duration_cast<std::chrono::microseconds>(d).count());
        };
        stats.applyUs += us(commitStart - applyStart);
        stats.commitUs += us(sendStart - commitStart);
        stats.sendUs += us(sendEnd - sendStart);
        for (auto& [session, last] : lastOfSession) {
            const auto s = sessions.find(session);
            if (s != sessions.end()) s->second.notes.clear();
        }
        return batch.size();
    }

    template <typename T>
    struct PartitionWriter {
        dds::Entity publisher;
        dds::Writer<T> writer;
    };

    StateServerConfig config;
    StateStore store;
    dds::Participant participant;
    dds::Entity requestTopic, replyTopic, noticeTopic;
    dds::Reader<marq_state_RequestBatch> requests;
    dds::GuardCondition waker;
    dds::WaitSet waitset;
    std::map<std::string, PartitionWriter<marq_state_ReplyBatch>> replyWriters;
    std::map<std::string, PartitionWriter<marq_state_Notice>> noticeWriters;
    std::map<std::string, Session> sessions;
    std::map<WatchId, WatchEntry> entries;
    std::map<std::pair<std::string, std::string>, WatchId> byKey;
    std::map<std::uint64_t, WatchId> subscriptions;
    std::vector<NoticeData> notices;
    std::uint64_t nextSubscriber = 1;
    int pendingTake = 0;
    std::chrono::steady_clock::time_point lastSweep{};
    static constexpr std::chrono::minutes kCacheIdle{5};
    StateServerStats stats;
};

StateServer::StateServer(StateServerConfig config)
    : impl_(std::make_unique<Impl>(std::move(config))) {}
StateServer::~StateServer() = default;

std::size_t StateServer::serveOnce(std::chrono::milliseconds timeout) {
    return impl_->serveOnce(timeout);
}
void StateServer::wake() { impl_->waker.trigger(); }
StateStore& StateServer::store() { return impl_->store; }
const StateServerStats& StateServer::stats() const { return impl_->stats; }

}  // namespace marq::net
