#include "marq/net/state_server.h"

#include <algorithm>
#include <deque>
#include <map>
#include <utility>
#include <vector>

#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/net/wire.h"
#include "state_protocol.h"
#include "yaml_reader.h"

namespace marq::net {
namespace {

using protocol::RequestKind;

struct Incoming {
    std::string session, replyTo, group, text, body;
    std::uint64_t id = 0, watch = 0;
    std::uint8_t kind = 0, mode = 0;
};

struct Outgoing {
    std::string session, replyTo;
    std::uint64_t id = 0, watch = 0;
    std::string body;  // encoded BatchResult
};

struct NoteData {
    std::uint64_t watch = 0;
    std::string group, xpath;
    std::vector<std::string> values;
};

struct Session {
    std::uint64_t highestSeen = 0;
    std::deque<Outgoing> cache;  // recent replies, oldest first
    std::vector<NoteData> notes;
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
        r.onlyKeys(state, "state", {"directory", "snapshot_every", "initial", "max_group"});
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
          requestTopic(dds::createTopic(participant, marq_state_Request_desc,
                                        protocol::requestTopic(config.transport.topicPrefix),
                                        protocol::requestQos())),
          replyTopic(dds::createTopic(participant, marq_state_Reply_desc,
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

    dds::Writer<marq_state_Reply>& replyWriter(const std::string& partition) {
        auto it = replyWriters.find(partition);
        if (it != replyWriters.end()) return it->second.writer;
        PartitionWriter<marq_state_Reply> pw;
        pw.publisher = dds::createPublisher(participant, dds::Qos().partitions({partition}));
        pw.writer = dds::Writer<marq_state_Reply>(pw.publisher.get(), replyTopic,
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
                const RequestTag tag{in.session, in.id};
                return store.applyBatch(ops, in.group, &tag);
            }
            case RequestKind::RegisterScript:
                if (in.text.size() > kMaxMessageBytes)
                    return invalid("script of " + std::to_string(in.text.size()) +
                                   " bytes, at most " + std::to_string(kMaxMessageBytes));
                return single(store.registerScript(in.text));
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
                const std::uint64_t sub = nextSubscriber++;
                entries[found->second].subscribers[sub] = Subscriber{in.session, in.mode == 1};
                subscriptions[sub] = found->second;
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

    void sendReply(const Outgoing& out, std::vector<NoteData>* notes) {
        marq_state_Reply reply{};
        reply.session = protocol::cstr(out.session);
        reply.id = out.id;
        reply.watch = out.watch;
        reply.seq = store.sequence();
        reply.body = protocol::octetsOf(out.body);
        std::vector<marq_state_Note> raw;
        std::vector<std::vector<char*>> values;
        if (notes != nullptr) {
            raw.resize(notes->size());
            values.resize(notes->size());
            for (std::size_t i = 0; i < notes->size(); ++i) {
                const NoteData& n = (*notes)[i];
                for (const auto& v : n.values) values[i].push_back(protocol::cstr(v));
                raw[i].watch = n.watch;
                raw[i].group = protocol::cstr(n.group);
                raw[i].xpath = protocol::cstr(n.xpath);
                raw[i].values._length = raw[i].values._maximum =
                    static_cast<uint32_t>(values[i].size());
                raw[i].values._buffer = values[i].data();
                raw[i].values._release = false;
            }
        }
        reply.notes._length = reply.notes._maximum = static_cast<uint32_t>(raw.size());
        reply.notes._buffer = raw.data();
        reply.notes._release = false;
        try {
            replyWriter(out.replyTo).write(reply);
        } catch (const Error& e) {
            // A reader that does not acknowledge (a stalled or vanished
            // device) must not stop the server; the client sends again and
            // gets the cached reply.
            ++stats.dropped;
            MARQ_LOG(Debug) << "reply to " << out.session << " not sent: " << e.what();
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

    std::size_t serveOnce(std::chrono::milliseconds timeout) {
        if (pendingTake == 0) waitset.wait(timeout);
        waker.clear();
        std::vector<Incoming> batch;
        pendingTake = 0;
        while (batch.size() < config.maxGroup) {
            const int n = requests.take(
                [&](const marq_state_Request& r, const dds_sample_info_t&) {
                    Incoming in;
                    in.session = protocol::str(r.session);
                    in.replyTo = protocol::str(r.reply_to);
                    in.group = protocol::str(r.group);
                    in.text = protocol::str(r.text);
                    in.body = std::string(protocol::bytesOf(r.body));
                    in.id = r.id;
                    in.watch = r.watch;
                    in.kind = r.kind;
                    in.mode = r.mode;
                    batch.push_back(std::move(in));
                },
                static_cast<int>(std::min<std::size_t>(64, config.maxGroup - batch.size())));
            if (n <= 0) break;
        }
        if (batch.size() >= config.maxGroup) pendingTake = 1;  // more may be waiting
        if (batch.empty()) return 0;
        stats.requests += batch.size();

        std::vector<Outgoing> replies;
        replies.reserve(batch.size());
        store.deferSync(true);
        for (const Incoming& in : batch) {
            if (!validSession(in.session) || !validReplyTo(in.replyTo)) {
                ++stats.rejected;
                MARQ_LOG(Warning) << "dropped a request without a valid session or reply partition";
                continue;
            }
            Session& session = sessions[in.session];
            Outgoing out{in.session, in.replyTo, in.id, 0, {}};
            const std::uint64_t seen = std::max(session.highestSeen, store.lastRequest(in.session));
            if (in.id <= seen) {
                ++stats.duplicates;
                const auto cached = std::find_if(session.cache.begin(), session.cache.end(),
                                                 [&](const Outgoing& o) { return o.id == in.id; });
                if (cached != session.cache.end()) {
                    out = *cached;
                    out.replyTo = in.replyTo;
                } else {
                    Result r;
                    r.message = "request " + std::to_string(in.id) + " of session " + in.session +
                                " was applied before; its results are no longer kept";
                    out.body = encodeBatchResult(single(std::move(r)));
                }
                replies.push_back(std::move(out));
                continue;
            }
            session.highestSeen = in.id;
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
        store.commit();
        store.deferSync(false);
        ++stats.groups;
        publishNotices();
        // The notes ride on the last reply of their session in this group.
        std::map<std::string, std::size_t> lastOfSession;
        for (std::size_t i = 0; i < replies.size(); ++i) lastOfSession[replies[i].session] = i;
        for (std::size_t i = 0; i < replies.size(); ++i) {
            Session& session = sessions[replies[i].session];
            const bool last = lastOfSession[replies[i].session] == i;
            sendReply(replies[i], last ? &session.notes : nullptr);
            if (last) session.notes.clear();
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
    dds::Reader<marq_state_Request> requests;
    dds::GuardCondition waker;
    dds::WaitSet waitset;
    std::map<std::string, PartitionWriter<marq_state_Reply>> replyWriters;
    std::map<std::string, PartitionWriter<marq_state_Notice>> noticeWriters;
    std::map<std::string, Session> sessions;
    std::map<WatchId, WatchEntry> entries;
    std::map<std::pair<std::string, std::string>, WatchId> byKey;
    std::map<std::uint64_t, WatchId> subscriptions;
    std::vector<NoticeData> notices;
    std::uint64_t nextSubscriber = 1;
    int pendingTake = 0;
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
