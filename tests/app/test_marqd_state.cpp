// marqd in the shared game state: the frame loop with a real marq-stated on
// loopback (a child process). The device's visible markers reach the
// server's document and the telemetry reader; marqd runs on without a
// server and joins when one appears.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <set>

#include "marq/app/device_state.h"
#include "marq/app/frame_loop.h"
#include "marq/app/pipeline.h"
#include "marq/net/state_client.h"
#include "marq/net/telemetry.h"
#include "net/dds_test_util.h"
#include "support/alloc_counter.h"
#include "support/ground_truth.h"

namespace {

using marq::net::test::eventually;
using marq::net::test::loopbackTransport;
using marq::net::test::ScratchDir;
using marq::net::test::ServerProcess;
using marq::testing::generated;
using std::chrono::milliseconds;

std::string joined(const std::vector<int>& ids) {
    std::string s;
    for (const int id : ids) s += (s.empty() ? "" : " ") + std::to_string(id);
    return s;
}

std::string attributeOf(marq::net::StateClient& client, const std::string& xpath) {
    const marq::net::Result r = client.getAttribute(xpath);
    return r.ok() && !r.values.empty() ? r.values.front()
                                       : "<" + std::string(statusName(r.status)) + ">";
}

std::set<int> truthIds() {
    std::set<int> ids;
    for (const auto& f : marq::testing::loadGroundTruth(generated("small.json")).frames)
        for (const auto& m : f.markers) ids.insert(m.id);
    return ids;
}

std::vector<int> idsOf(const std::string& text) {
    std::vector<int> ids;
    std::istringstream in(text);
    for (int id = 0; in >> id;) ids.push_back(id);
    return ids;
}

TEST(MarqdState, DeviceElementAndTelemetryFollowTheVisibleMarkers) {
    MARQ_SKIP_DDS_UNDER_EMULATOR();
    const ScratchDir dir;
    ServerProcess server(dir.path() / "state");
    server.start();

    marq::app::PipelineConfig config;
    config.source.path = generated("small.y4m");
    config.calibration = generated("small.calib.yaml");
    config.tracker.markerSizeM = 0.08;
    config.compositor.enabled = false;
    config.state.enabled = true;
    config.state.device = "kiosk1";
    config.state.offlineDirectory = dir.path() / "device";
    config.state.transport = loopbackTransport();
    auto pipeline = marq::app::buildPipeline(config);
    marq::app::DeviceState device(config.state);
    marq::net::TelemetryListener telemetry(loopbackTransport());
    auto reader = std::make_shared<marq::net::StateConnection>(loopbackTransport());
    ASSERT_TRUE(reader->waitForServer(milliseconds(10000)));
    marq::net::StateClient game(reader);
    ASSERT_TRUE(eventually([&] { return device.serverReachable(); }, milliseconds(10000)));

    marq::app::RunStats stats;
    marq::app::FrameLoop loop(*pipeline.source, *pipeline.tracker, nullptr, nullptr, stats);
    loop.setNetwork(&device);
    std::vector<std::vector<int>> seen;
    std::vector<marq::track::Detection> last;
    loop.setObserver(
        [&](const marq::capture::Frame&, std::span<const marq::track::Detection> found) {
            std::vector<int> ids;
            for (const auto& d : found) ids.push_back(d.id);
            std::sort(ids.begin(), ids.end());
            seen.push_back(ids);
            last.assign(found.begin(), found.end());
        });
    while (loop.runFrame()) {
    }
    ASSERT_EQ(seen.size(), 24u);

    // The video has ended; the device goes on with its last frame until the
    // server has the newest set (at most one update is ever in flight).
    const std::string xpath = device.xpath();
    ASSERT_TRUE(eventually(
        [&] {
            device.sendRequests();
            device.receiveReplies(seen.size() - 1, last);
            return device.counters().updatesAnswered == device.counters().updatesSent &&
                   attributeOf(game, xpath + "/@markers") == joined(seen.back());
        },
        milliseconds(10000)))
        << attributeOf(game, xpath + "/@markers") << " vs " << joined(seen.back());
    // `frame` names a frame that saw exactly this set.
    const std::size_t frame = std::stoul(attributeOf(game, xpath + "/@frame"));
    ASSERT_LT(frame, seen.size());
    EXPECT_EQ(seen[frame], seen.back()) << "frame " << frame;
    EXPECT_FALSE(seen.back().empty());
    EXPECT_GT(device.counters().updatesAnswered, 0u);
    EXPECT_EQ(device.counters().failures, 0u);

    std::vector<marq::net::MarkersSample> markers;
    std::vector<marq::net::HeartbeatSample> heartbeats;
    ASSERT_TRUE(eventually([&] {
        device.receiveReplies(seen.size() - 1, last);
        for (auto& m : telemetry.takeMarkers()) markers.push_back(std::move(m));
        for (auto& h : telemetry.takeHeartbeats()) heartbeats.push_back(std::move(h));
        return !markers.empty() && !heartbeats.empty();
    }));
    EXPECT_EQ(markers.back().device, "kiosk1");
    EXPECT_EQ(std::vector<int>(markers.back().ids.begin(), markers.back().ids.end()), seen.back());
    EXPECT_EQ(heartbeats.back().frame, seen.size() - 1);
    EXPECT_EQ(heartbeats.back().status, "online");
    const auto poses = telemetry.takePoses();
    ASSERT_FALSE(poses.empty()) << "a posed marker gives the camera pose";
    const auto& q = poses.back().orientation;
    EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-4);

    // A steady frame (nothing new to send or answer) costs no allocation.
    long sendAllocs = 0, receiveAllocs = 0;
    for (int i = 0; i < 100; ++i) {
        marq::test::startCountingAllocations();
        device.sendRequests();
        sendAllocs += marq::test::stopCountingAllocations();
        marq::test::startCountingAllocations();
        device.receiveReplies(seen.size() - 1, last);
        receiveAllocs += marq::test::stopCountingAllocations();
    }
    EXPECT_EQ(sendAllocs, 0);
    EXPECT_EQ(receiveAllocs, 0) << "the shared state's share of a frame allocates";
}

TEST(MarqdState, DaemonRunsWithoutAServerAndJoinsWhenOneAppears) {
    MARQ_SKIP_DDS_UNDER_EMULATOR();
    const ScratchDir dir;
    const auto config = dir.path() / "marqd.yaml";
    std::ofstream(config) << "source:\n  path: " << generated("small.y4m").string()
                          << "\n  pacing: realtime\n  loop: true\n"
                             "camera:\n  calibration: "
                          << generated("small.calib.yaml").string()
                          << "\ntracker:\n  marker_size: 0.08\n"
                             "compositor:\n  enabled: false\n"
                             "state:\n  enabled: true\n  device: handheld7\n  group: hall\n"
                             "  offline_directory: device\n"
                             "dds:\n  domain: "
                          << marq::net::test::testDomain()
                          << "\n  peers: [127.0.0.1]\n  interfaces: [lo]\n  lease_ms: 1000\n"
                             "  max_participants: 12\n";
    const std::string tag = "marqd-state-" + std::to_string(::getpid());
    const pid_t marqd = marq::testing::startProgram({MARQD_BINARY, "--config", config.string()},
                                                    {{"MARQ_LOG_LEVEL", "info"}}, tag);
    // No server: frames go on (the heartbeat counts them).
    marq::net::TelemetryListener telemetry(loopbackTransport());
    std::uint32_t offlineFrame = 0;
    ASSERT_TRUE(eventually(
        [&] {
            for (const auto& h : telemetry.takeHeartbeats())
                if (h.device == "handheld7") offlineFrame = std::max(offlineFrame, h.frame);
            return offlineFrame > 30;
        },
        milliseconds(10000)))
        << "marqd does not run without a server";
    int status = 0;
    ASSERT_EQ(::waitpid(marqd, &status, WNOHANG), 0) << "marqd ended";

    ServerProcess server(dir.path() / "state");
    server.start();
    auto reader = std::make_shared<marq::net::StateConnection>(loopbackTransport());
    ASSERT_TRUE(reader->waitForServer(milliseconds(10000)));
    marq::net::ClientOptions inHall;
    inHall.group = "hall";
    marq::net::StateClient game(reader, inHall);
    const std::string xpath = "/Game/Devices/Device[@id='handheld7']/@markers";
    std::string markers;
    ASSERT_TRUE(eventually(
        [&] {
            markers = attributeOf(game, xpath);
            return !markers.empty() && markers[0] != '<';
        },
        milliseconds(15000)))
        << markers;
    const std::set<int> truth = truthIds();
    for (const int id : idsOf(markers)) EXPECT_EQ(truth.count(id), 1u) << id << " in " << markers;
    // The markers change as the video plays: the element follows them.
    ASSERT_TRUE(
        eventually([&] { return attributeOf(game, xpath) != markers; }, milliseconds(10000)));

    ::kill(marqd, SIGTERM);
    const auto stopped = marq::testing::waitProgram(marqd, tag);
    EXPECT_EQ(stopped.exitCode, 0) << stopped.err;
    EXPECT_NE(stopped.err.find("shared state: server reachable"), std::string::npos) << stopped.err;
    EXPECT_NE(stopped.err.find("offline journal in"), std::string::npos) << stopped.err;
}

}  // namespace
