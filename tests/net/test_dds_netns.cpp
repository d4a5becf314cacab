// A real network partition: marq-stated and a device in two network
// namespaces joined by a veth pair (private 10.x addresses, created and
// removed here). The link goes down while the device writes, comes back, and
// the device's queued requests are reconciled: nothing lost, nothing twice.
// Needs root and `ip`; skipped otherwise.

#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <set>

#include "dds_test_util.h"
#include "marq/net/security_provisioning.h"
#include "marq/net/state_client.h"

namespace marq::net {
namespace {

using std::chrono::milliseconds;

constexpr int kItems = 40;

int run(const std::string& command) { return std::system((command + " >/dev/null 2>&1").c_str()); }

/// Two namespaces and a veth pair between them, removed on destruction.
class NetnsPair {
public:
    NetnsPair() {
        const int id = static_cast<int>(::getpid() % 200) + 20;
        server = "marq-srv-" + std::to_string(::getpid());
        device = "marq-dev-" + std::to_string(::getpid());
        serverAddress = "10.77." + std::to_string(id) + ".1";
        deviceAddress = "10.77." + std::to_string(id) + ".2";
        ok = run("ip netns add " + server) == 0 && run("ip netns add " + device) == 0 &&
             run("ip -n " + server + " link set lo up") == 0 &&
             run("ip -n " + device + " link set lo up") == 0 &&
             run("ip link add vs netns " + server + " type veth peer name vd netns " + device) ==
                 0 &&
             run("ip -n " + server + " addr add " + serverAddress + "/24 dev vs") == 0 &&
             run("ip -n " + device + " addr add " + deviceAddress + "/24 dev vd") == 0 &&
             run("ip -n " + server + " link set vs up") == 0 &&
             run("ip -n " + device + " link set vd up") == 0;
    }
    ~NetnsPair() {
        run("ip netns del " + server);
        run("ip netns del " + device);
    }
    void link(bool up) { run("ip -n " + device + " link set vd " + (up ? "up" : "down")); }

    bool ok = false;
    std::string server, device, serverAddress, deviceAddress;
};

TransportConfig deviceTransport() {
    TransportConfig t;
    t.domain = std::atoi(std::getenv("MARQ_NETNS_DOMAIN"));
    t.peers = {std::getenv("MARQ_NETNS_PEER")};
    t.interfaces = {"vd"};
    t.lease = milliseconds(1000);
    t.maxParticipants = 6;
    // The venue's "device" identity when the server runs with security.
    if (const char* venue = std::getenv("MARQ_NETNS_VENUE"); venue && *venue)
        t.security = provisionedSecurity(venue, "device");
    return t;
}

// The device, run by PartitionHeals inside the device namespace: writes one
// item every 100 ms whatever the link does, then waits until every request
// is answered and checks the server has each item exactly once.
TEST(DdsNetnsDevice, WritesThroughThePartition) {
    if (std::getenv("MARQ_NETNS_DOMAIN") == nullptr)
        GTEST_SKIP() << "run by DdsNetns.PartitionHeals";
    auto connection = std::make_shared<StateConnection>(deviceTransport());
    ASSERT_TRUE(connection->waitForServer(milliseconds(10000)));
    ClientOptions options;
    options.offlineDirectory = std::getenv("MARQ_NETNS_DIR");
    options.timeout = milliseconds(20000);
    options.retry = milliseconds(500);
    StateClient client(connection, options);
    std::set<StateClient::Ticket> tickets;
    for (int i = 0; i < kItems; ++i) {
        tickets.insert(
            client.send(StateRequest().addElement("/Log", "<e i='" + std::to_string(i) + "'/>")));
        std::printf("sent %d reachable %d\n", i, connection->serverReachable() ? 1 : 0);
        std::fflush(stdout);
        const auto next = std::chrono::steady_clock::now() + milliseconds(100);
        while (std::chrono::steady_clock::now() < next) connection->wait(milliseconds(20));
    }
    int ok = 0;
    ASSERT_TRUE(test::eventually(
        [&] {
            connection->poll();
            for (const auto& c : client.takeCompletions()) {
                EXPECT_TRUE(c.result.ok());
                ok += tickets.erase(c.ticket) == 1 ? 1 : 0;
            }
            return tickets.empty();
        },
        milliseconds(20000)));
    EXPECT_EQ(ok, kItems);
    const Result all = client.getAttribute("/Log/e/@i");
    std::multiset<std::string> seen(all.values.begin(), all.values.end());
    for (int i = 0; i < kItems; ++i) EXPECT_EQ(seen.count(std::to_string(i)), 1u) << i;
    EXPECT_EQ(all.values.size(), static_cast<std::size_t>(kItems));
}

/// The partition test with DDS Security off and on (true): authentication
/// and encryption must not change what a partition does to the requests.
class DdsNetns : public ::testing::TestWithParam<bool> {};

TEST_P(DdsNetns, PartitionHealsAndTheOfflineJournalIsReconciled) {
    MARQ_SKIP_DDS_UNDER_EMULATOR();
    if (::geteuid() != 0) GTEST_SKIP() << "needs root for ip netns";
    if (std::getenv("MARQ_NETNS_DOMAIN") != nullptr) GTEST_SKIP() << "inside the device";
    if (run("ip netns list") != 0) GTEST_SKIP() << "ip netns is not available";
    NetnsPair net;
    if (!net.ok) GTEST_SKIP() << "cannot create network namespaces and a veth pair here";
    const test::ScratchDir dir;
    const bool secure = GetParam();
    const auto venue = dir.path() / "venue";
    if (secure) test::provisionTestVenue(venue, {"device"});
    const int domain = test::testDomain();
    const auto config = dir.path() / "server.yaml";
    std::ofstream(config) << "dds:\n  domain: " << domain << "\n  peers: [" << net.deviceAddress
                          << ", " << net.serverAddress
                          << "]\n  interfaces: [vs]\n  lease_ms: 1000\n"
                          << "  max_participants: 6\n"
                          << (secure ? test::securityYaml(provisionedSecurity(venue, "server"))
                                     : std::string("  security: off\n"))
                          << "state:\n  directory: " << (dir.path() / "state").string() << "\n";
    {
        // The document to write into, before anyone connects.
        std::ofstream(dir.path() / "initial.xml") << "<Log/>";
        std::ofstream(config, std::ios::app)
            << "  initial: " << (dir.path() / "initial.xml").string() << "\n";
    }
    const pid_t server =
        marq::testing::startProgram({"/usr/sbin/ip", "netns", "exec", net.server,
                                     MARQ_STATED_BINARY, "--config", config.string()},
                                    {}, "netns-server");
    char self[4096] = {};
    ASSERT_GT(::readlink("/proc/self/exe", self, sizeof self - 1), 0);
    const pid_t device =
        marq::testing::startProgram({"/usr/sbin/ip", "netns", "exec", net.device, self,
                                     "--gtest_filter=DdsNetnsDevice.WritesThroughThePartition"},
                                    {{"MARQ_NETNS_DOMAIN", std::to_string(domain)},
                                     {"MARQ_NETNS_PEER", net.serverAddress},
                                     {"MARQ_NETNS_DIR", (dir.path() / "device").string()},
                                     {"MARQ_NETNS_VENUE", secure ? venue.string() : ""}},
                                    "netns-device");
    // Items 0..~8 go through, then the cable is pulled for 2.5 s (the device
    // keeps writing and notices the server gone after the 1 s lease), then
    // plugged back in.
    std::this_thread::sleep_for(milliseconds(1800));
    net.link(false);
    std::this_thread::sleep_for(milliseconds(2500));
    net.link(true);
    const auto result = marq::testing::waitProgram(device, "netns-device");
    ::kill(server, SIGTERM);
    const auto stopped = marq::testing::waitProgram(server, "netns-server");
    EXPECT_EQ(result.exitCode, 0) << result.out << result.err;
    EXPECT_NE(result.out.find("reachable 0"), std::string::npos)
        << "the device never saw the partition:\n"
        << result.out;
    EXPECT_NE(result.out.find("[  PASSED  ] 1 test"), std::string::npos) << result.out;
    EXPECT_EQ(stopped.exitCode, 0) << stopped.err;
}

INSTANTIATE_TEST_SUITE_P(Security, DdsNetns, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& param) {
                             return param.param ? std::string("On") : std::string("Off");
                         });

}  // namespace
}  // namespace marq::net
