#include "marq/link/handheld_link.h"

#include <poll.h>

#include <cerrno>
#include <random>

#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/link/handshake.h"
#include "marq/link/link_address.h"

namespace marq::link {
namespace {

std::uint64_t randomEpoch() {
    std::random_device device;
    const std::uint64_t e = (static_cast<std::uint64_t>(device()) << 32) ^ device();
    return e == 0 ? 1 : e;
}

/// The gateway's answer to our Hello, or nullopt (logged) within `timeout`.
std::optional<Welcome> awaitWelcome(LinkTransport& transport, std::chrono::milliseconds timeout,
                                    const std::string& address) {
    std::vector<std::byte> frame(transport.mtu());
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
        const Received r = transport.receive(frame);
        if (r.status == IoStatus::Closed) {
            MARQ_LOG(Info) << "link " << address << ": closed during the handshake";
            return std::nullopt;
        }
        if (r.status == IoStatus::Done) {
            const std::optional<Handshake> h =
                decodeHandshake(std::span<const std::byte>(frame.data(), r.bytes));
            if (h && std::holds_alternative<Welcome>(*h)) return std::get<Welcome>(*h);
            if (h && std::holds_alternative<Refuse>(*h))
                MARQ_LOG(Warning) << "link " << address
                                  << ": refused: " << std::get<Refuse>(*h).reason;
            else
                MARQ_LOG(Warning) << "link " << address << ": answered the Hello with no Welcome";
            return std::nullopt;
        }
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) {
            MARQ_LOG(Info) << "link " << address << ": no Welcome within " << timeout.count()
                           << " ms";
            return std::nullopt;
        }
        pollfd p{transport.fd(), POLLIN, 0};
        if (::poll(&p, 1, static_cast<int>(left.count())) < 0 && errno != EINTR)
            return std::nullopt;
    }
}

}  // namespace

HandheldLink::HandheldLink(HandheldOptions options, Connector connector)
    : options_(std::move(options)),
      connector_(connector ? std::move(connector) : Connector(connectLink)),
      endpoint_(std::make_unique<LinkEndpoint>(options_.endpoint)) {
    if (!validHandheldName(options_.handheld))
        throw Error("link: '" + options_.handheld + "' is not a device name");
    if (options_.epoch == 0) options_.epoch = randomEpoch();
}

bool HandheldLink::connect(std::span<const std::string> candidates) {
    endpoint_->detach();
    transport_.reset();
    gateway_.clear();
    for (const std::string& address : candidates)
        if (tryOne(address)) return true;
    return false;
}

bool HandheldLink::tryOne(const std::string& address) {
    std::unique_ptr<LinkTransport> transport;
    try {
        transport = connector_(address, options_.endpoint.frameBytes, options_.connectTimeout);
    } catch (const Error& e) {
        MARQ_LOG(Info) << e.what();
        return false;
    }
    std::vector<std::byte> frame(kMinFrameBytes + kMaxHandheldName);
    const Hello hello{options_.handheld,
                      options_.epoch,
                      endpoint_->acknowledged(),
                      endpoint_->delivered(),
                      static_cast<std::uint16_t>(options_.endpoint.frameBytes),
                      options_.endpoint.window};
    const std::size_t n = encodeHandshake(hello, frame);
    if (transport->send(std::span<const std::byte>(frame.data(), n)) != IoStatus::Done)
        return false;
    const std::optional<Welcome> w = awaitWelcome(*transport, options_.handshakeTimeout, address);
    if (!w) return false;
    if (w->downNext != endpoint_->delivered() + 1 ||
        !endpoint_->attach(*transport, w->upDelivered)) {
        MARQ_LOG(Warning) << "link " << address << ": a Welcome at uplink " << w->upDelivered
                          << ", downlink " << w->downNext << " does not fit the session (sent "
                          << endpoint_->nextSeq() - 1 << ", delivered " << endpoint_->delivered()
                          << ")";
        endpoint_->detach();
        return false;
    }
    transport_ = std::move(transport);
    gateway_ = address;
    resumed_ = w->resumed;
    ++links_;
    return true;
}

IoStatus HandheldLink::pump(MessageSink& sink) {
    if (!endpoint_->attached()) return IoStatus::Closed;
    const IoStatus status = endpoint_->pump(sink);
    if (status == IoStatus::Closed) {
        MARQ_LOG(Info) << "link " << gateway_ << ": dropped";
        transport_.reset();
        gateway_.clear();
    }
    return status;
}

}  // namespace marq::link
