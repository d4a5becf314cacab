#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "marq/base/error.h"
#include "marq/link/gateway_sessions.h"
#include "marq/link/handheld_link.h"
#include "marq/link/link_address.h"

using namespace marq::link;

namespace {

std::string socketPath(const std::string& name) {
    return (std::filesystem::temp_directory_path() /
            ("marq-roam-" + name + "-" + std::to_string(::getpid())))
        .string();
}

/// What the gateways publish for each other (DDS in marq-gatewayd): the
/// last records each one wrote, which outlive a gateway that is killed.
struct Published final : SessionDirectory {
    mutable std::mutex mutex;
    std::map<std::string, std::map<std::string, SessionRecord>> byGateway;
    void publish(const std::string& gateway, const std::vector<SessionRecord>& records) {
        const std::lock_guard lock(mutex);
        for (const SessionRecord& r : records) byGateway[gateway][r.handheld] = r;
    }
    std::vector<SessionRecord> sessionsOf(std::string_view handheld) const override {
        const std::lock_guard lock(mutex);
        std::vector<SessionRecord> out;
        for (const auto& [gateway, records] : byGateway) {
            const auto it = records.find(std::string(handheld));
            if (it != records.end()) out.push_back(it->second);
        }
        return out;
    }
};

/// The server behind the gateways: every relayed message, in arrival order.
struct Server {
    std::mutex mutex;
    std::map<std::string, std::vector<std::uint32_t>> applied;  // by handheld
    void apply(const std::string& handheld, std::uint32_t id) {
        const std::lock_guard lock(mutex);
        applied[handheld].push_back(id);
    }
};

/// One gateway in its own thread, as its own process would be: relays to
/// the server, answers each message with a reply carrying its id, and
/// publishes its records after every round.
class Gateway final : public RelaySink {
public:
    Gateway(std::string name, Server& server, Published& published, std::size_t maxLinks = 7)
        : name_(std::move(name)),
          address_("unix:" + socketPath(name_)),
          server_(server),
          published_(published),
          listener_(unixSeqpacketListen(socketPath(name_))),
          sessions_(*listener_, *this, &published, GatewayOptions{name_, maxLinks}),
          thread_([this] { run(); }) {}
    ~Gateway() override {
        stop_ = true;
        thread_.join();
        std::filesystem::remove(socketPath(name_));
    }
    const std::string& address() const { return address_; }
    std::uint64_t refused() const { return refused_; }

    void onUplink(const std::string& handheld, std::span<const std::byte> m) override {
        std::uint32_t id = 0;
        std::memcpy(&id, m.data(), 4);
        server_.apply(handheld, id);
        // A reply the handheld may lose with the link (the request session
        // fetches it again from the server's reply cache).
        sessions_.send(handheld, m.first(4));
    }
    void onLinkUp(const std::string&, bool) override { publish(); }
    void onLinkDown(const std::string&) override { publish(); }

private:
    void publish() { published_.publish(name_, sessions_.records()); }
    void run() {
        while (!stop_) {
            sessions_.poll();
            publish();
            refused_ = sessions_.refused();
            ::usleep(200);
        }
    }

    std::string name_, address_;
    Server& server_;
    Published& published_;
    std::unique_ptr<LinkListener> listener_;
    GatewaySessions sessions_;
    std::atomic<bool> stop_{false};
    std::atomic<std::uint64_t> refused_{0};
    std::thread thread_;
};

struct Replies final : MessageSink {
    std::vector<std::uint32_t> ids;
    void onMessage(std::span<const std::byte> m) override {
        std::uint32_t id = 0;
        std::memcpy(&id, m.data(), 4);
        ids.push_back(id);
    }
};

std::vector<std::byte> message(std::uint32_t id, std::size_t size) {
    std::vector<std::byte> m(std::max<std::size_t>(size, 4), std::byte{0x5a});
    std::memcpy(m.data(), &id, 4);
    return m;
}

/// Sends `count` messages from `handheld`, pumping, roaming when told.
struct Walker {
    explicit Walker(HandheldLink& l) : link(l) {}
    HandheldLink& link;
    Replies replies;
    std::uint32_t next = 0;
    void sendSome(std::uint32_t count, std::size_t size) {
        const std::uint32_t end = next + count;
        while (next < end) {
            if (link.attached() && link.send(message(next, size)) == LinkEndpoint::Offer::Accepted)
                ++next;
            link.pump(replies);
        }
    }
    /// Pumps until every frame sent is acknowledged.
    bool drain() {
        for (int i = 0; i < 20000 && !(link.attached() && link.endpoint().idle()); ++i) {
            link.pump(replies);
            ::usleep(100);
        }
        return link.attached() && link.endpoint().idle();
    }
};

void expectEachOnceInOrder(const std::vector<std::uint32_t>& applied, std::uint32_t count) {
    ASSERT_EQ(applied.size(), count) << "lost or duplicated";
    for (std::uint32_t i = 0; i < count; ++i) ASSERT_EQ(applied[i], i);
}

}  // namespace

TEST(LinkAddress, AddressesParseOrSayWhatIsWrong) {
    EXPECT_NO_THROW(checkLinkAddress("unix:/run/marq-gateway.sock"));
    EXPECT_NO_THROW(checkLinkAddress("l2cap:00:1A:7D:DA:71:13/129"));
    EXPECT_NO_THROW(checkLinkAddress("l2cap-random:C0:1A:7D:DA:71:13/129"));
    EXPECT_NO_THROW(checkLinkAddress("rfcomm:00:1A:7D:DA:71:13/3"));
    for (const char* bad : {"tcp:1.2.3.4", "unix:", "l2cap:00:1A:7D:DA:71/129",
                            "l2cap:00:1A:7D:DA:71:13/0", "l2cap:00:1A:7D:DA:71:13/256",
                            "rfcomm:00:1A:7D:DA:71:13/31", "rfcomm:00:1A:7D:DA:71:1G/3"}) {
        try {
            checkLinkAddress(bad);
            ADD_FAILURE() << bad << " was taken";
        } catch (const marq::Error& e) {
            EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
        }
    }
}

TEST(LinkRoaming, AHandheldRoamsBetweenTwoGatewaysAndNothingIsLostOrRelayedTwice) {
    Server server;
    Published published;
    Gateway g1("g1", server, published), g2("g2", server, published);
    HandheldOptions options;
    options.handheld = "handheld-1";
    HandheldLink link(options);
    Walker walker(link);
    const std::vector<std::string> candidates{g1.address(), g2.address()};
    ASSERT_TRUE(link.connect(candidates));
    EXPECT_EQ(link.gateway(), g1.address());
    EXPECT_FALSE(link.resumed());
    // 200 forced roams, alternating, with messages in flight at each one
    // (sent, not yet acknowledged: the new gateway must not relay the ones
    // the old one relayed, and must relay the others).
    for (int roam = 0; roam < 200; ++roam) {
        walker.sendSome(5, 40 + static_cast<std::size_t>(roam % 7) * 300);
        const std::string& to = roam % 2 == 0 ? g2.address() : g1.address();
        ASSERT_TRUE(link.connect(std::span(&to, 1))) << "roam " << roam;
        EXPECT_TRUE(link.resumed());
    }
    ASSERT_TRUE(walker.drain());
    const std::lock_guard lock(server.mutex);
    expectEachOnceInOrder(server.applied["handheld-1"], walker.next);
    EXPECT_EQ(link.links(), 201u);
    EXPECT_GT(link.endpoint().stats().framesResent, 0u) << "no roam had a frame in flight";
}

TEST(LinkRoaming, KillingAGatewayMidStreamLosesNothing) {
    Server server;
    Published published;
    auto g1 = std::make_unique<Gateway>("k1", server, published);
    Gateway g2("k2", server, published);
    HandheldOptions options;
    options.handheld = "handheld-2";
    HandheldLink link(options);
    Walker walker(link);
    const std::vector<std::string> candidates{g1->address(), g2.address()};
    ASSERT_TRUE(link.connect(candidates));
    walker.sendSome(300, 900);  // two frames each, some in flight
    g1.reset();                 // the gateway dies with the frames it holds
    for (int i = 0; i < 1000 && link.pump(walker.replies) != IoStatus::Closed; ++i) ::usleep(100);
    ASSERT_FALSE(link.attached());
    // The handheld goes to the neighbour by address; the dead one refuses.
    ASSERT_TRUE(link.connect(candidates));
    EXPECT_EQ(link.gateway(), g2.address());
    walker.sendSome(100, 900);
    ASSERT_TRUE(walker.drain());
    const std::lock_guard lock(server.mutex);
    expectEachOnceInOrder(server.applied["handheld-2"], walker.next);
}

TEST(LinkRoaming, SevenHandheldsPerGatewayAndTheEighthIsRefused) {
    Server server;
    Published published;
    Gateway g("cap", server, published);
    std::vector<std::unique_ptr<HandheldLink>> links;
    const std::vector<std::string> candidates{g.address()};
    for (int i = 0; i < 7; ++i) {
        HandheldOptions options;
        options.handheld = "hh-" + std::to_string(i);
        links.push_back(std::make_unique<HandheldLink>(options));
        ASSERT_TRUE(links.back()->connect(candidates)) << i;
    }
    HandheldOptions eighth;
    eighth.handheld = "hh-7";
    HandheldLink extra(eighth);
    EXPECT_FALSE(extra.connect(candidates));
    // The count is the gateway thread's, published after its round.
    for (int i = 0; i < 1000 && g.refused() == 0; ++i) ::usleep(1000);
    EXPECT_EQ(g.refused(), 1u);
    // The seven all carry traffic.
    std::vector<Walker> walkers;
    for (auto& l : links) walkers.emplace_back(*l);
    for (auto& w : walkers) w.sendSome(50, 200);
    for (auto& w : walkers) ASSERT_TRUE(w.drain());
    const std::lock_guard lock(server.mutex);
    for (int i = 0; i < 7; ++i)
        expectEachOnceInOrder(server.applied["hh-" + std::to_string(i)], 50);
}
