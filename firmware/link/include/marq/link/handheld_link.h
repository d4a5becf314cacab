#pragma once
/// \file
/// The handheld's end of its session (docs/gateway.md, "Roaming"): one
/// LinkEndpoint that lives as long as the session, carried by whichever
/// gateway welcomes it. connect() walks a list of gateway addresses (the
/// roaming graph's candidates, neighbours of the last gateway first) and
/// opens a link by address, without discovery: Hello, then Welcome, then
/// the endpoint sends again every frame the new gateway has not relayed.
///
/// The Hello carries the handheld's own position (what a gateway
/// acknowledged, what it delivered), so even a gateway that never heard of
/// the session resumes it where the handheld stands: the handheld's ring
/// holds every frame after its last acknowledgement.
///
/// Ownership: owns its endpoint and the current transport. Thread: none of
/// its own. Blocking: connect() blocks up to (link timeout + handshake
/// timeout) per address tried; send() and pump() never block.
/// Allocation: connect() allocates (a transport, maybe an endpoint);
/// send() and pump() do not.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "marq/link/link_endpoint.h"
#include "marq/link/link_transport.h"

namespace marq::link {

struct HandheldOptions {
    /// The handheld's device name (its certificate's CN).
    std::string handheld;
    /// The session's incarnation; 0 picks a random one.
    std::uint64_t epoch = 0;
    EndpointOptions endpoint;
    /// How long a gateway has to answer the Hello.
    std::chrono::milliseconds handshakeTimeout{500};
    /// How long one connect may take: an LE connection is 20-100 ms when
    /// the gateway advertises, a Classic page up to 1.3 s.
    std::chrono::milliseconds connectTimeout{2000};
};

/// Opens a link to an address (link_address.h's connectLink by default).
using Connector = std::function<std::unique_ptr<LinkTransport>(
    const std::string& address, std::size_t mtu, std::chrono::milliseconds timeout)>;

class HandheldLink {
public:
    explicit HandheldLink(HandheldOptions options, Connector connector = {});

    /// Tries `candidates` in order; true when one welcomed the session (the
    /// endpoint is attached to it). Failures are logged with the address.
    bool connect(std::span<const std::string> candidates);
    /// Reads, delivers to `sink`, writes. Closed: the link dropped; the
    /// session waits for the next connect().
    IoStatus pump(MessageSink& sink);
    LinkEndpoint::Offer send(std::span<const std::byte> message) {
        return endpoint_->send(message);
    }
    bool canSend() const { return endpoint_->canSend(); }
    bool attached() const { return endpoint_->attached(); }
    /// The descriptor to poll while attached, -1 otherwise.
    int fd() const { return attached() ? transport_->fd() : -1; }
    bool wantsWrite() const { return endpoint_->wantsWrite(); }

    /// The address of the gateway carrying the session ("" while detached).
    const std::string& gateway() const { return gateway_; }
    /// The last Welcome said the gateway knew the session (its own record
    /// or a neighbour's).
    bool resumed() const { return resumed_; }
    std::uint64_t epoch() const { return options_.epoch; }
    const LinkEndpoint& endpoint() const { return *endpoint_; }
    /// Links opened since the session began (the first one included).
    std::uint64_t links() const { return links_; }

private:
    bool tryOne(const std::string& address);

    HandheldOptions options_;
    Connector connector_;
    std::unique_ptr<LinkEndpoint> endpoint_;  // the session's, for its whole life
    std::unique_ptr<LinkTransport> transport_;
    std::string gateway_;
    bool resumed_ = false;
    std::uint64_t links_ = 0;
};

}  // namespace marq::link
