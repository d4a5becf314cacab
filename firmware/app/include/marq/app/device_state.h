#pragma once
/// \file
/// marqd in the shared game state (docs/marqd.md, "Shared state"): the
/// device's element in the server's document, kept current with what the
/// camera sees, and its telemetry. Only with MARQ_WITH_DDS.
///
/// The device owns one element, made on the first frame:
///
///     <Game><Devices><Device id="kiosk1" markers="3 7" frame="1234"/></Devices></Game>
///
/// - Early in a frame, when the visible markers changed, one multi-operation
///   request updates `markers` and `frame`; at most one is in flight, so a
///   slow or absent server never piles requests up (the newest set is sent
///   when the previous one is answered).
/// - Late in the frame, replies and notices are taken (never waiting), and
///   heartbeat, pose and visible markers are published best effort.
/// - Between frames (the loop's timer, while no frame comes) replies are
///   taken and the heartbeat goes on; its status says "camera lost" while
///   the camera is away, else whether a server is reachable.
/// - Without a server, requests are queued (and journaled with an offline
///   directory) and the frame loop runs on; the client sends them the moment
///   a server appears.
///
/// Thread safety: none; the frame loop's thread owns it.

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "marq/app/config.h"
#include "marq/app/frame_loop.h"

namespace marq::net {
class StateConnection;
class StateClient;
class TelemetryPublisher;
}  // namespace marq::net

namespace marq::app {

struct DeviceStateCounters {
    std::uint64_t updatesSent = 0;      ///< marker updates sent or queued
    std::uint64_t updatesAnswered = 0;  ///< ... and acknowledged by the server
    std::uint64_t failures = 0;         ///< requests the server refused
    std::uint64_t telemetryFrames = 0;  ///< frames whose telemetry was written
    std::uint64_t idleHeartbeats = 0;   ///< heartbeats written between frames
};

class DeviceState final : public FrameNetwork {
public:
    /// Joins the DDS domain (no server needed). Throws marq::Error for a bad
    /// offline directory or DDS configuration.
    /// `board`: the board file's name for the heartbeat ("" without one).
    explicit DeviceState(const net::StateConfig& config, std::string board = {});
    ~DeviceState() override;
    DeviceState(const DeviceState&) = delete;
    DeviceState& operator=(const DeviceState&) = delete;

    void sendRequests() override;
    void receiveReplies(std::uint64_t sequence,
                        std::span<const track::Detection> detections) override;
    void idle(capture::SourceState source) override;
    void noteCapture(const capture::CaptureCounters& counters) override;

    bool serverReachable() const;
    const std::string& device() const { return device_; }
    /// XPath of this device's element.
    const std::string& xpath() const { return xpath_; }
    const DeviceStateCounters& counters() const { return counters_; }
    /// "state server reachable, 12 marker updates" for the service status.
    std::string status() const;

private:
    void checkReply();
    /// Polls the connection, notes a change of reachability and takes replies.
    void service();
    const std::string& heartbeatStatus() const;
    void logFailure(const char* what, const std::string& message);

    std::string device_, xpath_;
    std::shared_ptr<net::StateConnection> connection_;
    std::unique_ptr<net::StateClient> client_;
    std::unique_ptr<net::TelemetryPublisher> telemetry_;
    bool registered_ = false;
    std::vector<std::uint64_t> registration_;
    std::uint64_t inFlight_ = 0;
    bool changed_ = false;
    /// The last update was refused: send the current set again.
    bool resend_ = false;
    std::uint64_t sequence_ = 0;
    std::vector<std::int32_t> visible_, sent_;
    std::string markersText_;
    std::string serverStatus_;  ///< "starting", "online" or "offline"
    bool cameraLost_ = false;
    std::int64_t lastFrameNs_ = 0;
    float fps_ = 0;
    std::uint32_t dropped_ = 0;  ///< the capture's drops so far (noteCapture)
    bool wasReachable_ = false;
    DeviceStateCounters counters_;
};

}  // namespace marq::app
