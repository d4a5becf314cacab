#include "marq/app/device_state.h"

#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>

#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/base/version.h"
#include "marq/net/security_provisioning.h"
#include "marq/net/state_client.h"
#include "marq/net/state_document.h"
#include "marq/net/telemetry.h"

namespace marq::app {
namespace {

std::string hostName() {
    char host[64] = "device";
    ::gethostname(host, sizeof host - 1);
    return host;
}

/// `state.device`, else (with DDS Security) the certificate's subject, else
/// the host name. A secured device publishes telemetry only under its
/// certificate's name, so a configured name must be that one.
std::string deviceName(const net::StateConfig& config) {
    if (!config.transport.security.enabled)
        return config.device.empty() ? hostName() : config.device;
    std::string subject = net::certificateDevice(config.transport.security.certificate);
    if (!config.device.empty() && config.device != subject)
        throw Error("state.device '" + config.device + "' is not the subject of " +
                    config.transport.security.certificate.string() + " (CN=" + subject +
                    "): with DDS Security a device speaks only under its certificate's name");
    return subject;
}

net::ClientOptions clientOptions(const net::StateConfig& config, const std::string& device) {
    net::ClientOptions o;
    o.session = device;
    o.group = config.group;
    o.offlineDirectory = config.offlineDirectory;
    return o;
}

// Room for more markers than a frame ever shows, so a frame reuses them.
constexpr std::size_t kMarkerCapacity = 256;

}  // namespace

DeviceState::DeviceState(const net::StateConfig& config, std::string board)
    : device_(deviceName(config)),
      xpath_("/Game/Devices/Device[@id='" + device_ + "']"),
      connection_(std::make_shared<net::StateConnection>(config.transport)),
      client_(std::make_unique<net::StateClient>(connection_, clientOptions(config, device_))),
      serverStatus_("starting") {
    if (config.telemetry)
        telemetry_ = std::make_unique<net::TelemetryPublisher>(
            config.transport, device_,
            net::DeviceIdentity{config.role, std::move(board), std::string(kVersion)});
    visible_.reserve(kMarkerCapacity);
    sent_.reserve(kMarkerCapacity);
    markersText_.reserve(kMarkerCapacity * 4);
    MARQ_LOG(Notice) << "shared state: device " << device_ << " in group " << config.group
                     << " on DDS domain " << config.transport.domain
                     << (config.transport.security.enabled ? " with DDS Security"
                                                           : " WITHOUT DDS Security")
                     << (config.offlineDirectory.empty()
                             ? std::string(", offline requests kept in memory")
                             : ", offline journal in " + config.offlineDirectory.string())
                     << (telemetry_ ? ", telemetry on" : "");
}

DeviceState::~DeviceState() = default;

bool DeviceState::serverReachable() const { return connection_->serverReachable(); }

std::string DeviceState::status() const {
    return std::string(serverReachable() ? "state server reachable" : "state server unreachable") +
           ", " + std::to_string(counters_.updatesAnswered) + "/" +
           std::to_string(counters_.updatesSent) + " marker updates acknowledged";
}

void DeviceState::logFailure(const char* what, const std::string& message) {
    ++counters_.failures;
    MARQ_LOG(Warning) << "shared state: " << what << " refused: " << message;
    if (telemetry_) telemetry_->lastError(std::string(what) + " refused: " + message);
}

void DeviceState::sendRequests() {
    if (!registered_) {
        // The device's element, made without a lock: each request fails
        // harmlessly (NoMatch, or "one root") when its part exists already,
        // so devices starting together never make two.
        registration_ = {
            client_->send(net::StateRequest().addElement("/", "<Game/>")),
            client_->send(net::StateRequest().addElement("/Game[not(Devices)]", "<Devices/>")),
            client_->send(net::StateRequest().addElement(
                "/Game/Devices[not(Device[@id='" + device_ + "'])]",
                "<Device id=\"" + net::xmlEscaped(device_) + "\" markers=\"\" frame=\"0\"/>"))};
        registered_ = true;
    }
    if (!changed_ || inFlight_ != 0) return;
    markersText_.clear();
    for (const std::int32_t id : visible_) {
        if (!markersText_.empty()) markersText_ += ' ';
        markersText_ += std::to_string(id);
    }
    inFlight_ = client_->send(net::StateRequest()
                                  .updateAttribute(xpath_ + "/@markers", markersText_)
                                  .updateAttribute(xpath_ + "/@frame", std::to_string(sequence_)));
    sent_ = visible_;
    changed_ = false;
    resend_ = false;
    ++counters_.updatesSent;
}

void DeviceState::checkReply() {
    for (auto it = registration_.begin(); it != registration_.end();) {
        if (const auto r = client_->receive(*it)) {
            if (!r->ok() && r->status != net::Status::NoMatch &&
                r->status != net::Status::InvalidArgument)
                logFailure("making the device element", r->results.back().message);
            it = registration_.erase(it);
        } else {
            ++it;
        }
    }
    if (inFlight_ != 0) {
        if (const auto r = client_->receive(inFlight_)) {
            inFlight_ = 0;
            if (r->ok()) {
                ++counters_.updatesAnswered;
            } else {
                logFailure("the visible-marker update", r->results.back().message);
                // The element is gone (a reset server document): make it again
                // and send the current set.
                if (r->status == net::Status::NoMatch) registered_ = false;
                resend_ = true;
            }
        }
    }
    // Requests replayed from the offline journal of an earlier run.
    for (const auto& c : client_->takeCompletions()) {
        if (!c.result.ok() && c.result.status != net::Status::NoMatch &&
            c.result.status != net::Status::InvalidArgument)
            logFailure("a request replayed after being offline",
                       c.result.results.empty() ? "" : c.result.results.back().message);
    }
}

const std::string& DeviceState::heartbeatStatus() const {
    static const std::string lost = "camera lost";
    return cameraLost_ ? lost : serverStatus_;
}

void DeviceState::service() {
    connection_->poll();
    const bool reachable = connection_->serverReachable();
    if (reachable != wasReachable_) {
        wasReachable_ = reachable;
        serverStatus_ = reachable ? "online" : "offline";
        if (reachable) {
            MARQ_LOG(Notice) << "shared state: server reachable; " << client_->pending()
                             << " queued requests go out now";
        } else {
            MARQ_LOG(Warning) << "shared state: no server reachable; running on, requests "
                                 "are queued";
        }
    }
    checkReply();
}

void DeviceState::noteCapture(const capture::CaptureCounters& counters) {
    // The heartbeat's field is 32 bits: ~4.5 years of drops at 30 fps.
    dropped_ = static_cast<std::uint32_t>(
        std::min<std::uint64_t>(counters.dropped, std::numeric_limits<std::uint32_t>::max()));
}

void DeviceState::idle(capture::SourceState source) {
    cameraLost_ = source == capture::SourceState::Lost;
    // Whatever is due goes out (the element, a refused update sent again):
    // the shared state does not wait for the camera.
    sendRequests();
    service();
    // The last frame's number; no frames means no rate.
    if (telemetry_) {
        telemetry_->heartbeat(static_cast<std::uint32_t>(sequence_), cameraLost_ ? 0.0F : fps_,
                              dropped_, heartbeatStatus());
        ++counters_.idleHeartbeats;
    }
}

void DeviceState::receiveReplies(std::uint64_t sequence,
                                 std::span<const track::Detection> detections) {
    sequence_ = sequence;
    const std::int64_t now = monotonicNs();
    if (lastFrameNs_ != 0 && now > lastFrameNs_) {
        const float instant = 1e9F / static_cast<float>(now - lastFrameNs_);
        fps_ = fps_ == 0 ? instant : 0.9F * fps_ + 0.1F * instant;
    }
    lastFrameNs_ = now;

    visible_.clear();
    for (const auto& d : detections) visible_.push_back(d.id);
    std::sort(visible_.begin(), visible_.end());
    visible_.erase(std::unique(visible_.begin(), visible_.end()), visible_.end());
    // Only what the server does not have yet: a set that changes and
    // changes back before the update went out needs no update.
    changed_ = resend_ || visible_ != sent_;
    cameraLost_ = false;
    service();

    if (telemetry_) {
        telemetry_->heartbeat(static_cast<std::uint32_t>(sequence), fps_, dropped_,
                              heartbeatStatus());
        telemetry_->markers(visible_);
        // The camera in the frame of the lowest-numbered posed marker: the
        // venue has no marker map yet, so that is the frame a reader can use.
        const track::Detection* anchor = nullptr;
        for (const auto& d : detections)
            if (d.hasPose && (anchor == nullptr || d.id < anchor->id)) anchor = &d;
        if (anchor != nullptr) {
            const Pose camera = anchor->markerToCamera.inverse();
            const Eigen::Quaterniond q(camera.R);
            telemetry_->pose({static_cast<float>(camera.t.x()), static_cast<float>(camera.t.y()),
                              static_cast<float>(camera.t.z())},
                             {static_cast<float>(q.x()), static_cast<float>(q.y()),
                              static_cast<float>(q.z()), static_cast<float>(q.w())});
        }
        ++counters_.telemetryFrames;
    }
}

}  // namespace marq::app
