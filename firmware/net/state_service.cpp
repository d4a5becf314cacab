#include "marq/net/state_service.h"

#include <algorithm>

#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/net/wire.h"

namespace marq::net {
namespace {

/// Cached replies of a quiet session go after this, long before the session
/// itself is forgotten.
constexpr std::chrono::minutes kCacheIdle{5};

bool validSession(std::string_view s) { return !s.empty() && s.size() <= 128; }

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

std::vector<std::string> currentSelection(const StateDocument& doc, std::string_view xpath) {
    pugi::xpath_query query;
    if (!compileXPath(std::string(xpath), query).ok()) return {};
    pugi::xpath_node_set set = query.evaluate_node_set(doc.dom());
    set.sort();
    std::vector<std::string> values;
    for (const auto& n : set)
        values.push_back(n.attribute() ? std::string(n.attribute().value()) : nodeXml(n.node()));
    return values;
}

std::uint64_t microseconds(std::chrono::steady_clock::duration d) {
    return static_cast<std::uint64_t>(
        std::chrono::duration_cast<std::chrono::microseconds>(d).count());
}

}  // namespace

StateService::StateService(StoreOptions store, std::size_t replyCache)
    : options_(store), store_(std::move(store)), replyCache_(replyCache) {}

ServedGroup StateService::serve(std::span<const RoutedRequest> requests,
                                std::chrono::steady_clock::time_point now) {
    ServedGroup out;
    if (requests.empty()) return out;
    stats_.requests += requests.size();
    out.replies.reserve(requests.size());
    const auto applyStart = std::chrono::steady_clock::now();
    store_.deferSync(true);
    for (const RoutedRequest& in : requests) serveOne(in, now, out);
    // Nothing is acknowledged, and nobody is notified, before it is durable.
    const auto commitStart = std::chrono::steady_clock::now();
    store_.commit();
    store_.deferSync(false);
    ++stats_.groups;
    stats_.applyUs += microseconds(commitStart - applyStart);
    stats_.commitUs += microseconds(std::chrono::steady_clock::now() - commitStart);
    for (RoutedReply& r : out.replies) r.reply.seq = store_.sequence();
    attachNotes(out);
    return out;
}

void StateService::serveOne(const RoutedRequest& routed, std::chrono::steady_clock::time_point now,
                            ServedGroup& group) {
    const RequestMessage& in = routed.request;
    if (!validSession(in.session)) {
        ++stats_.rejected;
        MARQ_LOG(Warning) << "dropped a request without a valid session";
        return;
    }
    auto found = sessions_.find(in.session);
    if (found == sessions_.end())
        found = sessions_.emplace(std::string(in.session), Session{}).first;
    Session& session = found->second;
    session.lastSeen = now;
    RoutedReply& out = group.replies.emplace_back();
    out.route = routed.route;
    out.reply.session = in.session;
    out.reply.id = in.id;
    // A floor above the request itself is nonsense; it cannot settle the request.
    session.handled.raiseFloor(std::min(in.answeredBelow, in.id));
    if (session.handled.contains(in.id) || store_.isSettled(in.session, in.id)) {
        ++stats_.duplicates;
        const auto cached = std::find_if(session.cache.begin(), session.cache.end(),
                                         [&](const CachedReply& c) { return c.id == in.id; });
        if (cached != session.cache.end()) {
            out.reply.watch = cached->watch;
            out.reply.body = cached->body;
        } else {
            Result r;
            r.message = "request " + std::to_string(in.id) + " of session " +
                        std::string(in.session) +
                        " was handled before; its results are no longer kept";
            out.reply.body = encodeBatchResult(single(std::move(r)));
        }
        return;
    }
    if (in.after != 0 && in.after < in.id && !session.handled.contains(in.after) &&
        !store_.isSettled(in.session, in.after)) {
        ++stats_.outOfOrder;
        out.reply.outOfOrder = true;
        return;
    }
    if (!session.handled.add(in.id)) {
        MARQ_LOG(Warning) << "session " << in.session << " has more than " << RequestLedger::kMaxIds
                          << " unanswered requests; the oldest is taken for answered";
    }
    BatchResult result;
    if (in.id == 0) {
        result = invalid("request id 0 is not valid (ids start at 1)");
    } else if (static_cast<std::uint8_t>(in.kind) >= kRequestKindCount) {
        result = invalid("unknown request kind " + std::to_string(static_cast<int>(in.kind)));
    } else if (!validGroupName(in.group)) {
        result = invalid("interest group '" + std::string(in.group.substr(0, 80)) +
                         "' is not valid (1-64 letters, digits, '_', '-', '.')");
    } else {
        result = handle(in, session, out.reply.watch, group);
    }
    if (result.status == Status::InvalidArgument) ++stats_.rejected;
    collectNotifications(group);
    out.reply.body = encodeReply(result);
    session.cache.push_back(CachedReply{in.id, out.reply.watch, out.reply.body});
    if (session.cache.size() > replyCache_) session.cache.pop_front();
}

BatchResult StateService::handle(const RequestMessage& in, Session& session,
                                 std::uint64_t& watchOut, ServedGroup& out) {
    const RequestTag tag{std::string(in.session), in.id, 0, in.answeredBelow};
    switch (in.kind) {
        case RequestKind::Batch: {
            std::vector<Operation> ops;
            try {
                ops = decodeBatch(in.body);
            } catch (const Error& e) {
                return invalid(e.what());
            }
            if (ops.empty()) return invalid("empty batch: send at least one operation");
            return store_.applyBatch(ops, in.group, &tag);
        }
        case RequestKind::RegisterScript:
            if (in.text.size() > kMaxMessageBytes)
                return invalid("script of " + std::to_string(in.text.size()) + " bytes, at most " +
                               std::to_string(kMaxMessageBytes));
            return single(store_.registerScript(in.text, &tag));
        case RequestKind::AddWatch: return addWatch(in, session, watchOut, out);
        case RequestKind::RemoveWatch: return removeWatch(in, session);
        case RequestKind::Ping: return single(Result{});
    }
    return invalid("unknown request kind " + std::to_string(static_cast<int>(in.kind)));
}

BatchResult StateService::addWatch(const RequestMessage& in, Session& session,
                                   std::uint64_t& watchOut, ServedGroup& out) {
    const auto key = std::make_pair(std::string(in.group), std::string(in.text));
    auto found = byKey_.find(key);
    if (found == byKey_.end()) {
        WatchId id = 0;
        Result r = store_.addWatch(in.group, in.text, id);
        if (!r.ok()) return single(std::move(r));
        entries_[id] = WatchEntry{key.first, key.second, {}};
        found = byKey_.emplace(key, id).first;
    }
    if (in.mode == 0 && std::find(out.asyncWatchGroups.begin(), out.asyncWatchGroups.end(),
                                  key.first) == out.asyncWatchGroups.end())
        out.asyncWatchGroups.push_back(key.first);
    // The same watch asked for again by its session (a device restarted
    // with its session kept) is the same subscription.
    auto& subscribers = entries_[found->second].subscribers;
    const auto again = std::find_if(subscribers.begin(), subscribers.end(), [&](const auto& e) {
        return e.second.session == in.session && e.second.sync == (in.mode == 1);
    });
    std::uint64_t sub = 0;
    if (again != subscribers.end()) {
        sub = again->first;
    } else {
        sub = nextSubscriber_++;
        subscribers[sub] = Subscriber{std::string(in.session), in.mode == 1};
        subscriptions_[sub] = found->second;
        ++session.watches;
    }
    watchOut = sub;
    Result r;
    r.values = currentSelection(store_.document(), in.text);
    return single(std::move(r));
}

BatchResult StateService::removeWatch(const RequestMessage& in, Session& session) {
    const auto sub = subscriptions_.find(in.watch);
    if (sub == subscriptions_.end() ||
        entries_[sub->second].subscribers[in.watch].session != in.session) {
        return single(Result::failure(
            Status::NoMatch,
            "session " + std::string(in.session) + " has no watch " + std::to_string(in.watch)));
    }
    WatchEntry& entry = entries_[sub->second];
    entry.subscribers.erase(in.watch);
    if (entry.subscribers.empty()) {
        store_.removeWatch(sub->second);
        byKey_.erase({entry.group, entry.xpath});
        entries_.erase(sub->second);
    }
    subscriptions_.erase(sub);
    --session.watches;
    std::erase_if(session.notes, [&](const NoteMessage& n) { return n.watch == in.watch; });
    return single(Result{});
}

void StateService::collectNotifications(ServedGroup& out) {
    for (Notification& n : store_.takeNotifications()) {
        const auto entry = entries_.find(n.watch);
        if (entry == entries_.end()) continue;
        bool async = false;
        for (const auto& subscription : entry->second.subscribers) {
            // Not a structured binding: the lambda below captures it.
            const std::uint64_t sub = subscription.first;
            const Subscriber& subscriber = subscription.second;
            if (!subscriber.sync) {
                async = true;
                continue;
            }
            auto& notes = sessions_[subscriber.session].notes;
            // Only the latest state matters: a newer note replaces an older one.
            const auto old = std::find_if(notes.begin(), notes.end(),
                                          [&](const NoteMessage& d) { return d.watch == sub; });
            NoteMessage note{sub, n.group, n.xpath, n.values};
            if (old != notes.end()) {
                *old = std::move(note);
            } else {
                notes.push_back(std::move(note));
            }
            ++stats_.notes;
        }
        // One notice per change, in order: a group commit holding two
        // changes of one watched path publishes both.
        if (async)
            out.notices.push_back(
                NoticeMessage{n.group, n.xpath, store_.sequence(), std::move(n.values)});
    }
}

void StateService::attachNotes(ServedGroup& out) {
    // The notes ride on the last reply of their session in this group.
    std::map<std::string_view, std::size_t> lastOfSession;
    for (std::size_t i = 0; i < out.replies.size(); ++i)
        lastOfSession[out.replies[i].reply.session] = i;
    for (const auto& [name, last] : lastOfSession) {
        const auto s = sessions_.find(name);
        if (s == sessions_.end()) continue;
        out.replies[last].reply.notes = std::move(s->second.notes);
        s->second.notes.clear();
    }
}

void StateService::expireSessions(std::chrono::steady_clock::time_point now) {
    if (now - lastSweep_ < std::chrono::seconds(1)) return;
    lastSweep_ = now;
    stats_.expired += store_.expireIdleSessions();
    const auto idle = options_.sessionIdle;
    const auto cacheIdle = idle.count() > 0
                               ? std::min<std::chrono::steady_clock::duration>(idle, kCacheIdle)
                               : kCacheIdle;
    for (auto it = sessions_.begin(); it != sessions_.end();) {
        Session& session = it->second;
        const auto quiet = now - session.lastSeen;
        if (quiet >= cacheIdle) session.cache.clear();
        if (idle.count() > 0 && quiet >= idle && session.watches == 0 && session.notes.empty()) {
            it = sessions_.erase(it);
            ++stats_.expired;
        } else {
            ++it;
        }
    }
    stats_.sessions = sessions_.size();
}

}  // namespace marq::net
