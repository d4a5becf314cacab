#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cctype>
#include <filesystem>
#include <vector>

#include "marq/base/error.h"
#include "marq/link/frame.h"
#include "marq/link/link_endpoint.h"
#include "marq/link/link_transport.h"

using namespace marq::link;

namespace {

struct Collector final : MessageSink {
    std::vector<std::vector<std::byte>> got;
    void onMessage(std::span<const std::byte> m) override { got.emplace_back(m.begin(), m.end()); }
};

std::string socketPath(const char* name) {
    return (std::filesystem::temp_directory_path() /
            (std::string("marq-link-") + name + "-" + std::to_string(::getpid())))
        .string();
}

}  // namespace

TEST(LinkUnix, ListenerAcceptsAndKeepsFrameBoundaries) {
    const std::string path = socketPath("listen");
    auto listener = unixSeqpacketListen(path);
    EXPECT_EQ(listener->accept(), nullptr) << "nobody waits yet";
    auto client = unixSeqpacketConnect(path);
    auto server = listener->accept();
    ASSERT_NE(server, nullptr);
    EXPECT_EQ(server->mtu(), kUnixDefaultMtu);
    std::array<std::byte, kUnixDefaultMtu> buffer{};
    const std::array<std::byte, 100> one{std::byte{1}};
    const std::array<std::byte, 7> two{std::byte{2}};
    ASSERT_EQ(client->send(one), IoStatus::Done);
    ASSERT_EQ(client->send(two), IoStatus::Done);
    Received r = server->receive(buffer);
    EXPECT_EQ(r.status, IoStatus::Done);
    EXPECT_EQ(r.bytes, 100u);
    r = server->receive(buffer);
    EXPECT_EQ(r.bytes, 7u);
    EXPECT_EQ(server->receive(buffer).status, IoStatus::WouldBlock);
    client.reset();
    EXPECT_EQ(server->receive(buffer).status, IoStatus::Closed);
    std::filesystem::remove(path);
}

TEST(LinkUnix, AFrameOverTheMtuClosesTheLink) {
    auto pair = unixSeqpacketPair(kMinFrameBytes);
    std::vector<std::byte> big(kMinFrameBytes + 1);
    EXPECT_EQ(pair.a->send(big), IoStatus::Closed) << "the sender's own contract";
    // A peer ignoring the MTU (a raw write on the socket).
    ASSERT_EQ(::send(pair.a->fd(), big.data(), big.size(), 0), static_cast<ssize_t>(big.size()));
    std::vector<std::byte> buffer(kMinFrameBytes);
    EXPECT_EQ(pair.b->receive(buffer).status, IoStatus::Closed);
}

TEST(LinkUnix, ConnectingToNothingNamesThePath) {
    try {
        unixSeqpacketConnect("/nonexistent/marq-link");
        FAIL() << "connected to nothing";
    } catch (const marq::Error& e) {
        EXPECT_NE(std::string(e.what()).find("unix:/nonexistent/marq-link"), std::string::npos)
            << e.what();
    }
    EXPECT_THROW(unixSeqpacketPair(10), marq::Error) << "an MTU below the protocol's minimum";
}

// RFCOMM's framing over a stream with a tiny send buffer, so frames are
// written in pieces and read back across several recv()s.
TEST(LinkStream, FramesSurviveAStreamThatCutsThemAnywhere) {
    int fds[2];
    ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds), 0);
    const int small = 2048;
    ::setsockopt(fds[0], SOL_SOCKET, SO_SNDBUF, &small, sizeof(small));
    ::setsockopt(fds[1], SOL_SOCKET, SO_RCVBUF, &small, sizeof(small));
    auto a = streamFramed(marq::UniqueFd(fds[0]), "stream-a", kRfcommMtu);
    auto b = streamFramed(marq::UniqueFd(fds[1]), "stream-b", kRfcommMtu);
    LinkEndpoint ea, eb;
    ASSERT_TRUE(ea.attach(*a, 0));
    ASSERT_TRUE(eb.attach(*b, 0));
    Collector ca, cb;
    std::vector<std::vector<std::byte>> sent;
    for (int i = 0; i < 200; ++i) {
        std::vector<std::byte> m(1 + (i * 97) % 3000);
        for (std::size_t k = 0; k < m.size(); ++k) m[k] = static_cast<std::byte>((i + k) & 0xff);
        while (ea.send(m) == LinkEndpoint::Offer::Busy) {
            ea.pump(ca);
            eb.pump(cb);
        }
        sent.push_back(std::move(m));
    }
    for (int round = 0; round < 2000 && cb.got.size() < sent.size(); ++round) {
        ea.pump(ca);
        eb.pump(cb);
    }
    ASSERT_EQ(cb.got.size(), sent.size());
    for (std::size_t i = 0; i < sent.size(); ++i) EXPECT_EQ(cb.got[i], sent[i]) << i;
    EXPECT_EQ(eb.stats().protocolErrors, 0u);
}

TEST(LinkStream, ALengthOverTheMtuClosesTheLink) {
    int fds[2];
    ASSERT_EQ(::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fds), 0);
    auto b = streamFramed(marq::UniqueFd(fds[1]), "stream-b", kRfcommMtu);
    const unsigned char prefix[2] = {0xff, 0xff};
    ASSERT_EQ(::write(fds[0], prefix, 2), 2);
    std::vector<std::byte> buffer(kRfcommMtu);
    EXPECT_EQ(b->receive(buffer).status, IoStatus::Closed);
    ::close(fds[0]);
}

// Without a radio (and, in the test container, without AF_BLUETOOTH) the
// Bluetooth backends must fail with the call and the address named, and
// refuse bad arguments before touching a socket.
TEST(LinkBluetooth, BackendsRefuseBadArgumentsAndNameWhatFailed) {
    if (!l2capAvailable()) {
        EXPECT_THROW(l2capListen("", {}), marq::Error);
    } else {
        L2capOptions bad;
        bad.psm = 0x1001;
        EXPECT_THROW(l2capListen("", bad), marq::Error) << "a Classic PSM on an LE channel";
        try {
            l2capConnect("not-an-address", LeAddressType::Public, {},
                         std::chrono::milliseconds(10));
            FAIL() << "connected to a bad address";
        } catch (const marq::Error& e) {
            EXPECT_NE(std::string(e.what()).find("not-an-address"), std::string::npos);
        }
        try {
            auto l = l2capListen("", {});
            GTEST_SKIP()
                << "this host has a Bluetooth controller; the radio is tested on the board";
        } catch (const marq::Error& e) {
            // "socket(AF_BLUETOOTH, SOCK_SEQPACKET, L2CAP)" without the
            // module, "bind l2cap:00:00:00:00:00:00/129" without an adapter.
            std::string what = e.what();
            for (char& c : what) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            EXPECT_NE(what.find("l2cap"), std::string::npos) << e.what();
        }
    }
    if (!rfcommAvailable()) {
        EXPECT_THROW(rfcommConnect("00:11:22:33:44:55", 1, std::chrono::milliseconds(10)),
                     marq::Error);
    } else {
        EXPECT_THROW(rfcommConnect("00:11:22:33:44:55", 31, std::chrono::milliseconds(10)),
                     marq::Error)
            << "channel 31";
        EXPECT_THROW(rfcommAdopt(marq::UniqueFd(), "AA:BB:CC:DD:EE:FF"), marq::Error);
    }
}
