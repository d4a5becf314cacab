// The AF_UNIX SOCK_SEQPACKET transport: the link semantics on one host, for
// the host tests and `marq bench gateway` (link_transport.h).

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "marq/base/error.h"
#include "marq/link/frame.h"
#include "marq/link/link_transport.h"
#include "seqpacket_link.h"

namespace marq::link {
namespace {

sockaddr_un addressOf(const std::string& path) {
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    if (path.empty() || path.size() >= sizeof(a.sun_path))
        throw Error("link: socket path '" + path + "' must be 1-" +
                    std::to_string(sizeof(a.sun_path) - 1) + " bytes");
    std::memcpy(a.sun_path, path.data(), path.size());
    return a;
}

void checkMtu(std::size_t mtu) {
    if (mtu < kMinFrameBytes || mtu > kMaxFrameBytes)
        throw Error("link: an MTU of " + std::to_string(mtu) + " is outside " +
                    std::to_string(kMinFrameBytes) + "-" + std::to_string(kMaxFrameBytes));
}

UniqueFd seqpacketSocket(const std::string& what) {
    const int fd = ::socket(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0);
    if (fd < 0) throw Error::fromErrno("link: socket(AF_UNIX, SOCK_SEQPACKET) for " + what, errno);
    return UniqueFd(fd);
}

}  // namespace

std::unique_ptr<LinkListener> unixSeqpacketListen(const std::string& path, std::size_t mtu) {
    checkMtu(mtu);
    const sockaddr_un a = addressOf(path);
    UniqueFd fd = seqpacketSocket(path);
    ::unlink(path.c_str());  // a stale socket of a process that died
    if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&a), sizeof(a)) < 0)
        throw Error::fromErrno("link: bind " + path, errno);
    // Seven handhelds per controller (issue's bar), reconnecting at once
    // after a neighbour went down: a backlog of 16 keeps none waiting.
    if (::listen(fd.get(), 16) < 0) throw Error::fromErrno("link: listen " + path, errno);
    return std::make_unique<detail::SeqpacketListener>(std::move(fd), mtu, "unix:" + path, nullptr);
}

std::unique_ptr<LinkTransport> unixSeqpacketConnect(const std::string& path, std::size_t mtu) {
    checkMtu(mtu);
    const sockaddr_un a = addressOf(path);
    UniqueFd fd = seqpacketSocket(path);
    int r = 0;
    do {
        r = ::connect(fd.get(), reinterpret_cast<const sockaddr*>(&a), sizeof(a));
    } while (r < 0 && errno == EINTR);
    if (r < 0) throw Error::fromErrno("link: connect unix:" + path, errno);
    return std::make_unique<detail::SeqpacketLink>(std::move(fd), mtu, "unix:" + path);
}

TransportPair unixSeqpacketPair(std::size_t mtu) {
    checkMtu(mtu);
    int fds[2];
    if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_CLOEXEC, 0, fds) < 0)
        throw Error::fromErrno("link: socketpair(AF_UNIX, SOCK_SEQPACKET)", errno);
    UniqueFd a(fds[0]), b(fds[1]);
    return {std::make_unique<detail::SeqpacketLink>(std::move(a), mtu, "unix:pair-a"),
            std::make_unique<detail::SeqpacketLink>(std::move(b), mtu, "unix:pair-b")};
}

}  // namespace marq::link
