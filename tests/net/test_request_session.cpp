// The request session (request_session.h) against the real server core
// (state_service.h: the RequestLedger, the reply cache, the StateStore and
// its journal) over a fake transport that loses, reorders and duplicates
// requests and replies, with a fake clock, and a server that is killed (-9)
// and restarted from its directory. Thousands of seeded random schedules;
// in none may an acknowledged operation be lost or applied twice, and a
// session's operations must be applied in the order it made them.
//
// A failure prints its seed; MARQ_SESSION_SEED=<seed> reruns that one alone.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "marq/net/link_messages.h"
#include "marq/net/request_session.h"
#include "marq/net/state_service.h"
#include "marq/net/wire.h"
#include "net_test_util.h"

namespace marq::net {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

/// A request as the fake network holds it (the session's views are valid
/// during send() only).
using SentRequest = LinkRequest;

std::string itemBatch(int item) {
    const Operation op{OpKind::AddElement,
                       "/Game/Items",
                       false,
                       {},
                       "<Item i=\"" + std::to_string(item) + "\"/>",
                       {}};
    return encodeBatch(std::vector<Operation>{op});
}

std::vector<int> itemsOf(const StateStore& store) {
    std::vector<int> out;
    for (const auto& v : store.document().getAttribute("/Game/Items/Item/@i").values)
        out.push_back(std::stoi(v));
    return out;
}

/// Probabilities of one schedule, drawn from its seed so that the schedules
/// range from a clean network to a very bad one.
struct Weather {
    double loseRequest, loseReply, duplicate, kill;
};

/// One random schedule: a session, a server, and the fake network between them.
class Schedule final : public RequestOutbox {
public:
    Schedule(std::uint64_t seed, const std::filesystem::path& dir)
        : rng_(seed), dir_(dir), session_(*this, sessionOptions(), [this] { return now_; }) {
        std::uniform_real_distribution<double> p(0.0, 0.3);
        weather_ = Weather{p(rng_), p(rng_), p(rng_), p(rng_) / 6};
        store_.directory = dir_;
        store_.sync = false;  // kill -9 loses no written page; only a power cut would
        // Snapshots every few units put the ledgers through the sessions file
        // too (in a third of the schedules: each costs four file writes).
        store_.snapshotEvery = std::uniform_int_distribution<int>(0, 2)(rng_) == 0 ? 6 : 0;
        startServer();
        StateStore& store = server_->store();
        if (!store.apply({OpKind::AddElement, "/", false, {}, "<Game><Items/></Game>", {}}).ok())
            throw std::runtime_error("cannot create the game");
        operations_ = std::uniform_int_distribution<int>(4, 16)(rng_);
    }

    bool reachable() const override { return server_.has_value(); }
    void send(const RequestMessage& request) override {
        // Written while no server is matched: DDS delivers it to nobody.
        if (!server_) return;
        toServer_.push_back(SentRequest::of(request));
    }

    /// Runs the schedule; returns what went wrong ("" when nothing did).
    std::string run() {
        const int steps = std::uniform_int_distribution<int>(30, 120)(rng_);
        for (int step = 0; step < steps || made_ < operations_; ++step) randomStep();
        if (!heal()) return "the session did not settle: " + state();
        return check();
    }

private:
    static SessionOptions sessionOptions() {
        SessionOptions o;
        o.session = "kiosk";
        o.group = "hall";
        o.retry = milliseconds(1000);
        return o;
    }

    bool chance(double p) { return std::bernoulli_distribution(p)(rng_); }
    std::size_t pick(std::size_t n) {
        return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_);
    }

    void startServer() {
        server_.emplace(store_, 32);
        ++instances_;
    }

    void randomStep() {
        switch (std::uniform_int_distribution<int>(0, 9)(rng_)) {
            case 0:
            case 1:
                if (made_ < operations_) makeOperation();
                break;
            case 2:
            case 3:
            case 4: deliverRequests(); break;
            case 5:
            case 6:
            case 7: deliverReply(); break;
            case 8: tick(std::uniform_int_distribution<int>(0, 1500)(rng_)); break;
            case 9:
                if (!server_) {
                    restart();
                } else if (kills_ < 3 && chance(weather_.kill * 4)) {
                    kill();
                }
                break;
        }
    }

    void makeOperation() {
        const int item = ++made_;
        itemOf_[session_.submitBatch(itemBatch(item), true)] = item;
    }

    /// Serves a group of 1-4 requests taken in any order; each may be lost
    /// or delivered twice, and so may each reply.
    void deliverRequests(bool andKill = false) {
        if (!server_ || toServer_.empty()) return;
        std::vector<SentRequest> group;
        const std::size_t n = 1 + pick(std::min<std::size_t>(4, toServer_.size()));
        for (std::size_t i = 0; i < n && !toServer_.empty(); ++i) {
            const std::size_t at = pick(toServer_.size());
            SentRequest r = toServer_[at];
            if (chance(weather_.duplicate)) {
                toServer_.push_back(r);
            } else {
                toServer_.erase(toServer_.begin() + static_cast<std::ptrdiff_t>(at));
            }
            if (!chance(weather_.loseRequest)) group.push_back(std::move(r));
        }
        std::vector<RoutedRequest> routed;
        for (const SentRequest& r : group) routed.push_back(RoutedRequest{r.view(), 0});
        ServedGroup served = server_->serve(routed, now_);
        // Killed after the group was applied and journaled, before a reply left.
        if (andKill) return;
        for (RoutedReply& r : served.replies) {
            if (chance(weather_.loseReply)) continue;
            if (chance(weather_.duplicate)) toClient_.push_back(r.reply);
            toClient_.push_back(std::move(r.reply));
        }
    }

    void deliverReply() {
        if (toClient_.empty()) return;
        const std::size_t at = pick(toClient_.size());
        const ReplyMessage reply = std::move(toClient_[at]);
        toClient_.erase(toClient_.begin() + static_cast<std::ptrdiff_t>(at));
        lastReplyAt_ = now_;
        session_.onReply(reply);
        collect();
    }

    void tick(int ms) {
        now_ += milliseconds(ms);
        // The DDS connection retries only while a server is matched.
        if (server_) session_.retryOverdue(lastReplyAt_);
    }

    /// kill -9: the process's memory is gone (ledgers, reply cache, the
    /// requests in its queue); what the store wrote to its journal stays.
    /// Replies already on the wire may still arrive.
    void kill() {
        if (chance(0.5)) deliverRequests(true);
        server_.reset();
        toServer_.clear();
        ++kills_;
    }

    void restart() {
        startServer();
        session_.serverAppeared(true);
    }

    void collect() {
        for (Completion& c : session_.takeCompletions()) {
            const auto item = itemOf_.find(c.ticket);
            if (item == itemOf_.end()) {
                problems_ << "a completion for ticket " << c.ticket << " nobody sent; ";
                continue;
            }
            if (!c.result.ok())
                problems_ << "item " << item->second << " failed: " << statusName(c.result.status)
                          << "; ";
            if (!acknowledged_.insert(item->second).second)
                problems_ << "item " << item->second << " acknowledged twice; ";
        }
    }

    /// The network recovers: everything is delivered, in order, until the
    /// session has nothing left in flight.
    bool heal() {
        if (!server_) restart();
        for (int round = 0; round < 200; ++round) {
            if (session_.pendingCount() == 0 && toServer_.empty() && toClient_.empty()) return true;
            std::vector<SentRequest> group;
            group.swap(toServer_);
            std::vector<RoutedRequest> routed;
            for (const SentRequest& r : group) routed.push_back(RoutedRequest{r.view(), 0});
            for (RoutedReply& r : server_->serve(routed, now_).replies)
                toClient_.push_back(std::move(r.reply));
            std::vector<ReplyMessage> replies;
            replies.swap(toClient_);
            for (const ReplyMessage& reply : replies) {
                lastReplyAt_ = now_;
                session_.onReply(reply);
            }
            collect();
            tick(1100);
        }
        return false;
    }

    std::string check() {
        std::ostringstream out;
        out << problems_.str();
        // What the server holds now, and what a server restarted from its
        // directory holds: the same.
        const std::vector<int> live = itemsOf(server_->store());
        server_.reset();
        startServer();
        const std::vector<int> recovered = itemsOf(server_->store());
        if (recovered != live) out << "a restart changed the items; ";
        std::map<int, int> times;
        for (const int item : recovered) ++times[item];
        for (const auto& [item, n] : times)
            if (n > 1) out << "item " << item << " applied " << n << " times; ";
        for (const int item : acknowledged_)
            if (times.count(item) == 0) out << "acknowledged item " << item << " lost; ";
        for (int item = 1; item <= made_; ++item)
            if (acknowledged_.count(item) == 0) out << "item " << item << " never acknowledged; ";
        if (!std::is_sorted(recovered.begin(), recovered.end()))
            out << "applied out of the order sent; ";
        if (!out.str().empty()) out << state();
        return out.str();
    }

    std::string state() const {
        std::ostringstream out;
        out << "[" << made_ << " operations, " << kills_ << " kills, " << session_.pendingCount()
            << " pending; items:";
        for (const int item : itemsOf(server_->store())) out << " " << item;
        out << "]";
        return out.str();
    }

    std::mt19937_64 rng_;
    std::filesystem::path dir_;
    Weather weather_{};
    StoreOptions store_;
    std::optional<StateService> server_;
    Clock::time_point now_{std::chrono::hours(1)};
    Clock::time_point lastReplyAt_{};
    RequestSession session_;
    std::vector<SentRequest> toServer_;
    std::vector<ReplyMessage> toClient_;
    std::map<RequestSession::Ticket, int> itemOf_;
    std::set<int> acknowledged_;
    std::ostringstream problems_;
    int operations_ = 0, made_ = 0, kills_ = 0, instances_ = 0;
};

/// Runs schedule `seed` in a fresh directory; "" when it passed.
std::string runSchedule(std::uint64_t seed, const std::filesystem::path& root) {
    const std::filesystem::path dir = root / std::to_string(seed);
    std::string problem;
    try {
        problem = Schedule(seed, dir).run();
    } catch (const std::exception& e) {
        problem = std::string("threw: ") + e.what();
    }
    std::filesystem::remove_all(dir);
    return problem;
}

constexpr std::uint64_t kFirstSeed = 0x5e55'1011;
constexpr int kSchedules = 10000;

/// tmpfs when there is one: an fsync there costs nothing, and the schedules
/// model kill -9, which loses no page the store wrote, so nothing is missed.
std::filesystem::path fastScratch() {
    std::error_code ec;
    if (std::filesystem::is_directory("/dev/shm", ec) && ::access("/dev/shm", W_OK) == 0)
        return "/dev/shm";
    return std::filesystem::temp_directory_path();
}

TEST(RequestSession, NoRandomScheduleLosesOrDoublesAnAcknowledgedOperation) {
    const test::ScratchDir root(fastScratch());
    if (const char* only = std::getenv("MARQ_SESSION_SEED")) {
        const std::uint64_t seed = std::strtoull(only, nullptr, 0);
        const std::string problem = runSchedule(seed, root.path());
        EXPECT_EQ(problem, "") << "seed " << seed;
        return;
    }
    int failed = 0;
    for (int i = 0; i < kSchedules; ++i) {
        const std::uint64_t seed = kFirstSeed + static_cast<std::uint64_t>(i);
        const std::string problem = runSchedule(seed, root.path());
        if (problem.empty()) continue;
        ADD_FAILURE() << "schedule seed " << seed << " (rerun with MARQ_SESSION_SEED=" << seed
                      << "): " << problem;
        if (++failed == 5) break;  // the first few tell the story
    }
}

}  // namespace
}  // namespace marq::net
