#pragma once
/// \file
/// Link addresses as configuration and the roaming graph spell them, and
/// opening a link to one (docs/gateway.md, "Links"):
///
///     unix:PATH                         AF_UNIX SOCK_SEQPACKET (host tests, bench)
///     l2cap:AA:BB:CC:DD:EE:FF/PSM       LE L2CAP CoC, public address
///     l2cap-random:AA:BB:CC:DD:EE:FF/PSM  the same, random (static) address
///     rfcomm:AA:BB:CC:DD:EE:FF/CHANNEL  RFCOMM
///
/// Thread: any. connectLink() blocks up to its timeout (see link_transport.h).

#include <chrono>
#include <memory>
#include <string>

#include "marq/link/link_transport.h"

namespace marq::link {

/// Throws marq::Error naming the address and what is wrong with it.
void checkLinkAddress(const std::string& address);

/// Opens a link to `address` (checkLinkAddress's errors, then the
/// transport's). `mtu`: the frame size the session needs (AF_UNIX opens
/// with it, L2CAP asks for it).
std::unique_ptr<LinkTransport> connectLink(const std::string& address, std::size_t mtu,
                                           std::chrono::milliseconds timeout);

}  // namespace marq::link
