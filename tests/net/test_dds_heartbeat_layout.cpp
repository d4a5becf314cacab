// Telemetry across versions: a device of this release and one of a later
// release, whose Heartbeat has fields appended (idl/heartbeat_next.idl),
// exchange heartbeats over real DDS in both directions. The type is
// @appendable (firmware/net/idl/marq_state.idl); were it @final, the writer
// and reader of different layouts would not even match.

#include <gtest/gtest.h>

#include <chrono>
#include <optional>
#include <string>
#include <thread>

#include "dds_test_util.h"
#include "marq/net/dds_entity.h"
#include "state_protocol.h"

// The later layout under a C name of its own; the DDS type name inside its
// descriptor stays "marq_state::Heartbeat".
#define marq_state_Heartbeat marq_next_Heartbeat
#define marq_state_Heartbeat_desc marq_next_Heartbeat_desc
#include "heartbeat_next.h"
#undef marq_state_Heartbeat
#undef marq_state_Heartbeat_desc

namespace marq::net {
namespace {

using std::chrono::milliseconds;

/// A writer of type W and a reader of type R on one topic, in two
/// participants of the test's domain.
template <typename W, typename R>
class Link {
public:
    Link(const dds_topic_descriptor_t& writerType, const dds_topic_descriptor_t& readerType)
        : domain_(dds::Domain::acquire(test::testDomain(),
                                       cycloneConfigXml(test::loopbackTransport()))),
          sending_(domain_, dds::Qos()),
          receiving_(domain_, dds::Qos()),
          writerTopic_(dds::createTopic(sending_, writerType, kTopic, qos())),
          readerTopic_(dds::createTopic(receiving_, readerType, kTopic, qos())),
          writer_(sending_.get(), writerTopic_, qos()),
          reader_(receiving_.get(), readerTopic_, qos()) {}

    /// Writes `sample` once matched; the first sample read back, if any
    /// arrives within two seconds.
    template <typename Copy>
    std::optional<Copy> send(const W& sample, Copy (*copy)(const R&)) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
        while (writer_.matchedReaders() == 0 && std::chrono::steady_clock::now() < deadline)
            std::this_thread::sleep_for(milliseconds(5));
        if (writer_.matchedReaders() == 0) return std::nullopt;
        writer_.write(sample);
        std::optional<Copy> out;
        while (!out && std::chrono::steady_clock::now() < deadline) {
            reader_.take([&](const R& s, const dds_sample_info_t&) { out = copy(s); });
            if (!out) std::this_thread::sleep_for(milliseconds(5));
        }
        return out;
    }

private:
    static constexpr const char* kTopic = "marq_test/telemetry/heartbeat";
    static dds::Qos qos() {
        dds::Qos q;
        q.reliable().volatileDurability().keepLast(1);
        return q;
    }

    std::shared_ptr<dds::Domain> domain_;
    dds::Participant sending_, receiving_;
    dds::Entity writerTopic_, readerTopic_;
    dds::Writer<W> writer_;
    dds::Reader<R> reader_;
};

struct Seen {
    std::string device, status, gateway;
    std::uint64_t timeNs = 0;
    std::uint32_t frame = 0, dropped = 0;
    float fps = 0;
};

Seen seenByThisRelease(const marq_state_Heartbeat& s) {
    return Seen{
        protocol::str(s.device), protocol::str(s.status), {}, s.time_ns, s.frame, s.dropped, s.fps};
}

Seen seenByNextRelease(const marq_next_Heartbeat& s) {
    return Seen{protocol::str(s.device),
                protocol::str(s.status),
                protocol::str(s.gateway),
                s.time_ns,
                s.frame,
                s.dropped,
                s.fps};
}

TEST(DdsHeartbeatLayout, ANewerDeviceIsHeardByAnOlderListener) {
    MARQ_SKIP_DDS_UNDER_EMULATOR();
    Link<marq_next_Heartbeat, marq_state_Heartbeat> link(marq_next_Heartbeat_desc,
                                                         marq_state_Heartbeat_desc);
    const std::string device = "kiosk-7", status = "tracking", gateway = "gw-2";
    marq_next_Heartbeat sample{};
    sample.device = protocol::cstr(device);
    sample.time_ns = 1234567890;
    sample.frame = 42;
    sample.fps = 29.5F;
    sample.status = protocol::cstr(status);
    sample.dropped = 3;
    sample.gateway = protocol::cstr(gateway);
    const std::optional<Seen> seen = link.send(sample, &seenByThisRelease);
    ASSERT_TRUE(seen) << "an older reader did not receive a newer heartbeat";
    EXPECT_EQ(seen->device, "kiosk-7");
    EXPECT_EQ(seen->timeNs, 1234567890U);
    EXPECT_EQ(seen->frame, 42U);
    EXPECT_FLOAT_EQ(seen->fps, 29.5F);
    EXPECT_EQ(seen->status, "tracking");
    EXPECT_EQ(seen->dropped, 3U);
}

TEST(DdsHeartbeatLayout, AnOlderDeviceIsHeardByANewerListener) {
    MARQ_SKIP_DDS_UNDER_EMULATOR();
    Link<marq_state_Heartbeat, marq_next_Heartbeat> link(marq_state_Heartbeat_desc,
                                                         marq_next_Heartbeat_desc);
    const std::string device = "kiosk-3", status = "camera lost";
    marq_state_Heartbeat sample{};
    sample.device = protocol::cstr(device);
    sample.time_ns = 987654321;
    sample.frame = 7;
    sample.fps = 30.0F;
    sample.status = protocol::cstr(status);
    sample.dropped = 5;
    const std::optional<Seen> seen = link.send(sample, &seenByNextRelease);
    ASSERT_TRUE(seen) << "a newer reader did not receive an older heartbeat";
    EXPECT_EQ(seen->device, "kiosk-3");
    EXPECT_EQ(seen->timeNs, 987654321U);
    EXPECT_EQ(seen->frame, 7U);
    EXPECT_FLOAT_EQ(seen->fps, 30.0F);
    EXPECT_EQ(seen->status, "camera lost");
    EXPECT_EQ(seen->dropped, 5U);
    // What the older writer lacks reads as zero.
    EXPECT_EQ(seen->gateway, "");
}

}  // namespace
}  // namespace marq::net
