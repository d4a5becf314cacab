// RFCOMM for Classic-only handhelds (link_transport.h): a stream, framed by
// streamFramed(). A gateway gets the socket from BlueZ (the profile's
// NewConnection hands over the descriptor, so BlueZ keeps SDP and the
// pairing); a handheld may connect itself.

#include <bluetooth/bluetooth.h>
#include <bluetooth/rfcomm.h>
#include <sys/socket.h>

#include <cerrno>

#include "../seqpacket_link.h"
#include "marq/base/error.h"
#include "marq/link/link_transport.h"

namespace marq::link {

bool rfcommAvailable() { return true; }

std::unique_ptr<LinkTransport> rfcommAdopt(UniqueFd socket, const std::string& peer,
                                           std::size_t mtu) {
    if (socket.get() < 0) throw Error("link: RFCOMM: no socket to adopt for " + peer);
    return streamFramed(std::move(socket), "rfcomm:" + peer, mtu);
}

std::unique_ptr<LinkTransport> rfcommConnect(const std::string& address, std::uint8_t channel,
                                             std::chrono::milliseconds timeout, std::size_t mtu) {
    if (channel < 1 || channel > 30)
        throw Error("link: RFCOMM channel " + std::to_string(channel) + " is outside 1-30");
    sockaddr_rc remote{};
    remote.rc_family = AF_BLUETOOTH;
    remote.rc_channel = channel;
    if (address.size() != 17 || ::str2ba(address.c_str(), &remote.rc_bdaddr) < 0)
        throw Error("link: '" + address + "' is not a Bluetooth address (AA:BB:CC:DD:EE:FF)");
    const int fd = ::socket(AF_BLUETOOTH, SOCK_STREAM | SOCK_CLOEXEC, BTPROTO_RFCOMM);
    if (fd < 0) throw Error::fromErrno("link: socket(AF_BLUETOOTH, SOCK_STREAM, RFCOMM)", errno);
    UniqueFd owned(fd);
    const std::string what = address + "/" + std::to_string(channel);
    detail::setNonBlocking(fd, what.c_str());
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&remote), sizeof(remote)) < 0) {
        if (errno != EINPROGRESS) throw Error::fromErrno("link: connect rfcomm:" + what, errno);
        detail::finishConnect(fd, static_cast<int>(timeout.count()), "connect rfcomm:" + what);
    }
    return streamFramed(std::move(owned), "rfcomm:" + what, mtu);
}

}  // namespace marq::link
