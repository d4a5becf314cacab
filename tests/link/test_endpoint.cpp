#include <gtest/gtest.h>
#include <sys/socket.h>

#include <array>
#include <cstring>
#include <random>
#include <vector>

#include "marq/link/handshake.h"
#include "marq/link/link_endpoint.h"
#include "marq/link/link_transport.h"
#include "support/alloc_counter.h"

using namespace marq::link;

namespace {

/// Message i: its number in the first 4 bytes, then bytes derived from it,
/// so order, loss, duplication and corruption are all visible.
std::vector<std::byte> message(std::uint32_t i, std::size_t size) {
    std::vector<std::byte> m(std::max<std::size_t>(size, 4));
    std::memcpy(m.data(), &i, 4);
    for (std::size_t k = 4; k < m.size(); ++k) m[k] = static_cast<std::byte>((i * 31 + k) & 0xff);
    return m;
}

struct Collector final : MessageSink {
    std::vector<std::vector<std::byte>> got;
    void onMessage(std::span<const std::byte> m) override { got.emplace_back(m.begin(), m.end()); }
};

/// Pumps both ends until neither moves.
void settle(LinkEndpoint& a, MessageSink& sa, LinkEndpoint& b, MessageSink& sb) {
    for (int round = 0; round < 10000; ++round) {
        const auto before = a.stats().framesSent + a.stats().acksSent + b.stats().framesSent +
                            b.stats().acksSent + a.stats().framesReceived +
                            b.stats().framesReceived;
        a.pump(sa);
        b.pump(sb);
        const auto after = a.stats().framesSent + a.stats().acksSent + b.stats().framesSent +
                           b.stats().acksSent + a.stats().framesReceived + b.stats().framesReceived;
        if (after == before && !a.wantsWrite() && !b.wantsWrite()) return;
    }
    FAIL() << "the endpoints never settled";
}

}  // namespace

TEST(LinkEndpoint, SmallMessagesArriveInOrderAndAreAcknowledged) {
    auto pair = unixSeqpacketPair();
    LinkEndpoint a, b;
    ASSERT_TRUE(a.attach(*pair.a, 0));
    ASSERT_TRUE(b.attach(*pair.b, 0));
    Collector sa, sb;
    for (std::uint32_t i = 0; i < 20; ++i)
        ASSERT_EQ(a.send(message(i, 40)), LinkEndpoint::Offer::Accepted);
    settle(a, sa, b, sb);
    ASSERT_EQ(sb.got.size(), 20u);
    for (std::uint32_t i = 0; i < 20; ++i) EXPECT_EQ(sb.got[i], message(i, 40));
    EXPECT_TRUE(a.idle()) << "every frame acknowledged";
    EXPECT_EQ(b.delivered(), 20u);
    EXPECT_EQ(a.acknowledged(), 20u);
    // Acks rode on nothing (b sent no data), so b sent Ack frames, far fewer than frames.
    EXPECT_GE(b.stats().acksSent, 1u);
    EXPECT_LE(b.stats().acksSent, 20u / 8 + 2);
}

TEST(LinkEndpoint, LargeMessagesAreFragmentedAndReassembledExactly) {
    auto pair = unixSeqpacketPair();
    LinkEndpoint a, b;
    ASSERT_TRUE(a.attach(*pair.a, 0));
    ASSERT_TRUE(b.attach(*pair.b, 0));
    Collector sa, sb;
    const std::size_t payload = a.options().frameBytes - kFrameHeaderBytes;
    const std::size_t sizes[] = {payload - 1, payload, payload + 1, 3 * payload,
                                 a.maxMessageBytes()};
    std::uint32_t i = 0;
    for (const std::size_t size : sizes) {
        while (a.send(message(i, size)) == LinkEndpoint::Offer::Busy) settle(a, sa, b, sb);
        ++i;
    }
    settle(a, sa, b, sb);
    ASSERT_EQ(sb.got.size(), std::size(sizes));
    for (std::uint32_t k = 0; k < std::size(sizes); ++k) EXPECT_EQ(sb.got[k], message(k, sizes[k]));
    // 1 + 1 + 2 + 3 + 64 frames.
    EXPECT_EQ(a.nextSeq() - 1, 71u);
    EXPECT_EQ(a.send(message(99, a.maxMessageBytes() + 1)), LinkEndpoint::Offer::TooLarge);
}

TEST(LinkEndpoint, ASlowReceiverStopsTheSenderAtTheWindow) {
    auto pair = unixSeqpacketPair();
    EndpointOptions options;
    options.window = 8;
    LinkEndpoint a(options), b(options);
    ASSERT_TRUE(a.attach(*pair.a, 0));
    ASSERT_TRUE(b.attach(*pair.b, 0));
    Collector sa, sb;
    // b does not read: after 8 unacknowledged frames a holds one message
    // staged and refuses the next.
    std::uint32_t accepted = 0;
    while (a.send(message(accepted, 100)) == LinkEndpoint::Offer::Accepted) ++accepted;
    EXPECT_EQ(accepted, 9u) << "8 in flight + 1 staged";
    EXPECT_EQ(a.stats().framesSent, 8u);
    EXPECT_EQ(a.stats().busy, 1u);
    EXPECT_FALSE(a.canSend());
    // The receiver reads; the window opens and the staged one goes.
    settle(a, sa, b, sb);
    EXPECT_TRUE(a.canSend());
    ASSERT_EQ(sb.got.size(), 9u);
    for (std::uint32_t i = 0; i < 9; ++i) EXPECT_EQ(sb.got[i], message(i, 100));
}

TEST(LinkEndpoint, AFullKernelBufferIsWaitedOutNotLost) {
    // A large window: the socket buffer (not the window) fills first, send()
    // sees EAGAIN and the frames wait in the ring.
    auto pair = unixSeqpacketPair();
    EndpointOptions options;
    options.window = 4096;
    LinkEndpoint a(options), b(options);
    ASSERT_TRUE(a.attach(*pair.a, 0));
    ASSERT_TRUE(b.attach(*pair.b, 0));
    Collector sa, sb;
    const std::uint32_t count = 3000;
    for (std::uint32_t i = 0; i < count; ++i)
        ASSERT_EQ(a.send(message(i, 400)), LinkEndpoint::Offer::Accepted);
    EXPECT_LT(a.stats().framesSent, count) << "the kernel took everything; test nothing";
    EXPECT_TRUE(a.wantsWrite());
    settle(a, sa, b, sb);
    ASSERT_EQ(sb.got.size(), count);
    for (std::uint32_t i = 0; i < count; ++i) ASSERT_EQ(sb.got[i], message(i, 400));
}

TEST(LinkEndpoint, ASessionResumesOnANewLinkWithoutLossOrDuplicates) {
    LinkEndpoint a, b;
    Collector sa, sb;
    auto first = unixSeqpacketPair();
    ASSERT_TRUE(a.attach(*first.a, 0));
    ASSERT_TRUE(b.attach(*first.b, 0));
    for (std::uint32_t i = 0; i < 10; ++i) a.send(message(i, 700));  // 2 frames each
    settle(a, sa, b, sb);
    // Five more go out, b reads only part of them, then the link dies.
    for (std::uint32_t i = 10; i < 15; ++i) a.send(message(i, 700));
    // b takes what has arrived, then the link dies under both ends with
    // frames in flight (a's last ones never left its ring).
    b.pump(sb);
    for (int i = 15; i < 18; ++i) a.send(message(static_cast<std::uint32_t>(i) + 100, 700));
    ASSERT_EQ(a.nextSeq() - 1, 36u);
    ASSERT_LT(b.delivered(), 36u) << "nothing in flight: the test would resend nothing";
    // The link dies with frames in flight: b's end sees it go, a's end
    // finds out on its next pump, and the unread frames are lost with the
    // sockets.
    b.detach();
    ::shutdown(first.b->fd(), SHUT_RDWR);
    EXPECT_EQ(a.pump(sa), IoStatus::Closed);
    EXPECT_FALSE(a.attached());
    first = TransportPair{};

    // The handshake on the new link exchanges what each delivered.
    auto second = unixSeqpacketPair();
    const std::uint32_t aDelivered = a.delivered(), bDelivered = b.delivered();
    ASSERT_TRUE(a.attach(*second.a, bDelivered));
    ASSERT_TRUE(b.attach(*second.b, aDelivered));
    settle(a, sa, b, sb);
    ASSERT_EQ(sb.got.size(), 18u);
    for (std::uint32_t i = 0; i < 18; ++i)
        EXPECT_EQ(sb.got[i], message(i < 15 ? i : i + 100, 700)) << i;
    EXPECT_GT(a.stats().framesResent, 0u);
    EXPECT_TRUE(a.idle());
}

TEST(LinkEndpoint, AttachRefusesASmallerLinkAndImpossiblePositions) {
    LinkEndpoint a;
    auto small = unixSeqpacketPair(256);
    EXPECT_FALSE(a.attach(*small.a, 0)) << "MTU 256 under the session's 512-byte frames";
    auto pair = unixSeqpacketPair();
    EXPECT_FALSE(a.attach(*pair.a, 1)) << "the peer cannot have delivered an unsent frame";
    EXPECT_TRUE(a.attach(*pair.a, 0));
}

TEST(LinkEndpoint, ATakenOverSessionContinuesItsNumbers) {
    // A neighbour gateway's endpoint starts where the record says.
    auto pair = unixSeqpacketPair();
    LinkEndpoint handheld, gateway;
    Collector sh, sg;
    gateway.resumeAt(/*nextSeq=*/41, /*delivered=*/17);
    handheld.resumeAt(/*nextSeq=*/18, /*delivered=*/40);
    ASSERT_TRUE(gateway.attach(*pair.a, 40));
    ASSERT_TRUE(handheld.attach(*pair.b, 17));
    handheld.send(message(1, 20));
    gateway.send(message(2, 20));
    settle(handheld, sh, gateway, sg);
    ASSERT_EQ(sg.got.size(), 1u);
    ASSERT_EQ(sh.got.size(), 1u);
    EXPECT_EQ(gateway.delivered(), 18u);
    EXPECT_EQ(handheld.delivered(), 41u);
}

TEST(LinkEndpoint, APeerBreakingTheProtocolIsDisconnected) {
    auto pair = unixSeqpacketPair();
    LinkEndpoint b;
    Collector sb;
    ASSERT_TRUE(b.attach(*pair.b, 0));
    // Frame 5 first: a gap a reliable link never has.
    std::array<std::byte, kFrameHeaderBytes> frame{};
    FrameHeader h;
    h.seq = 5;
    encodeHeader(h, frame);
    ASSERT_EQ(pair.a->send(frame), IoStatus::Done);
    EXPECT_EQ(b.pump(sb), IoStatus::Closed);
    EXPECT_EQ(b.stats().protocolErrors, 1u);
    EXPECT_TRUE(sb.got.empty());
}

namespace {
struct Counting final : MessageSink {
    std::uint64_t count = 0, bytes = 0;
    void onMessage(std::span<const std::byte> m) override {
        ++count;
        bytes += m.size();
    }
};
}  // namespace

TEST(LinkEndpoint, SendingAndDeliveringAllocateNothing) {
    auto pair = unixSeqpacketPair();
    LinkEndpoint a, b;
    ASSERT_TRUE(a.attach(*pair.a, 0));
    ASSERT_TRUE(b.attach(*pair.b, 0));
    const std::vector<std::byte> small = message(1, 200), large = message(2, 5000);
    Counting sa, sb;
    marq::test::startCountingAllocations();
    for (int i = 0; i < 200; ++i) {
        a.send(i % 10 == 0 ? large : small);
        b.send(small);
        a.pump(sa);
        b.pump(sb);
    }
    for (int i = 0; i < 50; ++i) {
        a.pump(sa);
        b.pump(sb);
    }
    const long allocations = marq::test::stopCountingAllocations();
    EXPECT_EQ(allocations, 0);
    EXPECT_EQ(sb.count, 200u);
    EXPECT_EQ(sa.count, 200u);
}

// The property: whatever the points at which links drop, every message sent
// by either end is delivered exactly once, in order. Seeds are fixed so a
// failure is reproducible (the seed is in the message).
TEST(LinkEndpoint, RandomLinkDropsLoseAndDuplicateNothing) {
    for (const std::uint32_t seed : {1u, 7u, 42u, 1234u, 99991u}) {
        std::mt19937 rng(seed);
        EndpointOptions options;
        options.window = static_cast<std::uint16_t>(4 + rng() % 60);
        LinkEndpoint a(options), b(options);
        Collector sa, sb;
        std::uint32_t sentA = 0, sentB = 0;
        int drops = 0;
        TransportPair link = unixSeqpacketPair();
        ASSERT_TRUE(a.attach(*link.a, 0));
        ASSERT_TRUE(b.attach(*link.b, 0));
        for (int step = 0; step < 3000; ++step) {
            const unsigned what = rng() % 100;
            if (what < 40) {
                const std::size_t size = 4 + rng() % (rng() % 8 == 0 ? a.maxMessageBytes() : 600);
                if (a.send(message(sentA, size)) == LinkEndpoint::Offer::Accepted) ++sentA;
            } else if (what < 60) {
                if (b.send(message(sentB, 4 + rng() % 300)) == LinkEndpoint::Offer::Accepted)
                    ++sentB;
            } else if (what < 98) {
                // One end or both move: the ends run at different paces.
                if (rng() % 2 != 0) a.pump(sa);
                if (rng() % 2 != 0) b.pump(sb);
            } else {
                // The link drops here, whatever is in flight; a new one opens.
                const std::uint32_t aDelivered = a.delivered(), bDelivered = b.delivered();
                a.detach();
                b.detach();
                link = unixSeqpacketPair();
                ++drops;
                ASSERT_TRUE(a.attach(*link.a, bDelivered)) << "seed " << seed;
                ASSERT_TRUE(b.attach(*link.b, aDelivered)) << "seed " << seed;
            }
        }
        settle(a, sa, b, sb);
        ASSERT_EQ(sb.got.size(), sentA) << "seed " << seed;
        ASSERT_EQ(sa.got.size(), sentB) << "seed " << seed;
        for (std::uint32_t i = 0; i < sentA; ++i) {
            std::uint32_t n = 0;
            std::memcpy(&n, sb.got[i].data(), 4);
            ASSERT_EQ(n, i) << "seed " << seed;
            ASSERT_EQ(sb.got[i], message(i, sb.got[i].size())) << "seed " << seed;
        }
        for (std::uint32_t i = 0; i < sentB; ++i) {
            std::uint32_t n = 0;
            std::memcpy(&n, sa.got[i].data(), 4);
            ASSERT_EQ(n, i) << "seed " << seed;
        }
        EXPECT_GT(drops, 20) << "seed " << seed;
        EXPECT_GT(a.stats().framesResent + b.stats().framesResent, 0u) << "seed " << seed;
    }
}
