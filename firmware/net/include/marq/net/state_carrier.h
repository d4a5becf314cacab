#pragma once
/// \file
/// What carries the sessions of one StateConnection (state_client.h) to a
/// state server: DDS (dds/state_client.cpp, one participant) or, later, a
/// link to a Bluetooth relay gateway (docs/gateway.md). The connection and
/// its clients see only this, so marqd and marq-exhibitd do not care which
/// one carries them. A carrier is the RequestOutbox of its sessions and
/// hands them the replies and notices it receives; no rule of the request
/// protocol lives in a carrier (request_session.h keeps them all).
///
/// Ownership: a StateConnection owns its carrier. The carrier borrows the
/// sessions attached to it until they detach.
/// Thread: none of its own; the connection's thread calls everything, and
/// session callbacks run inside poll() on it.

#include <chrono>
#include <string>

#include "marq/net/request_session.h"

namespace marq::net {

class StateCarrier : public RequestOutbox {
public:
    /// Handles everything that arrived (replies, notices) and resends what
    /// is due, without blocking.
    virtual void poll() = 0;
    /// Waits up to `timeout` for something to arrive; does not poll().
    virtual void waitForInput(std::chrono::milliseconds timeout) = 0;
    /// Routes replies and the group's notices to `session` until detach().
    /// Throws marq::Error when a session of that name is already attached.
    virtual void attach(RequestSession& session) = 0;
    virtual void detach(const RequestSession& session) = 0;
    /// Waits until `group`'s notices are matched, at most `timeout`; false
    /// if they are not.
    virtual bool waitForNotices(const std::string& group, std::chrono::milliseconds timeout) = 0;
    /// The device owning the sessions when the carrier proves it (DDS
    /// Security: the certificate's subject); empty otherwise.
    virtual std::string sessionOwner() const = 0;
    /// Why no server is reachable, for a blocking call's error message
    /// ("no server reachable on DDS domain 17").
    virtual std::string unreachableReason() const = 0;
    /// This connection's name on its carrier.
    virtual const std::string& id() const = 0;
    /// While held, requests are kept back and written together when the
    /// last hold is released (StateConnection::Batch).
    virtual void hold() = 0;
    virtual void release() = 0;
    /// Writes what is held now.
    virtual void flush() = 0;
};

}  // namespace marq::net
