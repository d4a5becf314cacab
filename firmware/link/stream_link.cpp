// A byte stream as a LinkTransport (link_transport.h, streamFramed): the
// RFCOMM transport's framing, kept apart from the socket so the host tests
// exercise it over AF_UNIX SOCK_STREAM.

#include <sys/socket.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "byte_order.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/link/frame.h"
#include "marq/link/link_transport.h"
#include "seqpacket_link.h"

namespace marq::link {
namespace {

constexpr std::size_t kPrefix = 2;

class StreamLink final : public LinkTransport {
public:
    StreamLink(UniqueFd socket, std::string peer, std::size_t mtu)
        : socket_(std::move(socket)),
          peer_(std::move(peer)),
          mtu_(mtu),
          in_(2 * (kPrefix + mtu)),
          out_(kPrefix + mtu) {
        if (mtu < kMinFrameBytes || mtu > kMaxFrameBytes)
            throw Error("link: an MTU of " + std::to_string(mtu) + " is outside " +
                        std::to_string(kMinFrameBytes) + "-" + std::to_string(kMaxFrameBytes));
        detail::setNonBlocking(socket_.get(), peer_.c_str());
    }

    std::size_t mtu() const override { return mtu_; }
    int fd() const override { return socket_.get(); }
    const std::string& peer() const override { return peer_; }
    bool pendingOutput() const override { return outSent_ < outBytes_; }

    IoStatus flush() override {
        while (outSent_ < outBytes_) {
            const ssize_t n = ::send(socket_.get(), out_.data() + outSent_, outBytes_ - outSent_,
                                     MSG_DONTWAIT | MSG_NOSIGNAL);
            if (n > 0) {
                outSent_ += static_cast<std::size_t>(n);
                continue;
            }
            if (n < 0 && errno == EINTR) continue;
            if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return IoStatus::WouldBlock;
            return IoStatus::Closed;
        }
        return IoStatus::Done;
    }

    IoStatus send(std::span<const std::byte> frame) override {
        if (frame.size() > mtu_) return IoStatus::Closed;
        const IoStatus pending = flush();
        if (pending != IoStatus::Done) return pending;
        detail::put16(out_.data(), static_cast<std::uint16_t>(frame.size()));
        std::memcpy(out_.data() + kPrefix, frame.data(), frame.size());
        outBytes_ = kPrefix + frame.size();
        outSent_ = 0;
        // Taken: a tail the kernel refuses now goes with the next flush().
        return flush() == IoStatus::Closed ? IoStatus::Closed : IoStatus::Done;
    }

    Received receive(std::span<std::byte> buffer) override {
        if (flush() == IoStatus::Closed) return {IoStatus::Closed, 0};
        for (;;) {
            if (const std::optional<Received> r = takeBuffered(buffer)) return *r;
            const ssize_t n =
                ::recv(socket_.get(), in_.data() + inBytes_, in_.size() - inBytes_, MSG_DONTWAIT);
            if (n > 0) {
                inBytes_ += static_cast<std::size_t>(n);
                continue;
            }
            if (n == 0) return {IoStatus::Closed, 0};
            if (errno == EINTR) continue;
            if (errno == EAGAIN || errno == EWOULDBLOCK) return {IoStatus::WouldBlock, 0};
            return {IoStatus::Closed, 0};
        }
    }

private:
    /// A whole frame from the buffer, a Closed for a length over the MTU,
    /// or nullopt when more bytes are needed.
    std::optional<Received> takeBuffered(std::span<std::byte> buffer) {
        if (inBytes_ < kPrefix) return std::nullopt;
        const std::size_t length = detail::get16(in_.data());
        if (length > mtu_ || length > buffer.size()) {
            MARQ_LOG(Warning) << "link " << peer_ << ": a frame of " << length
                              << " bytes, over the MTU " << mtu_ << "; closing";
            return Received{IoStatus::Closed, 0};
        }
        if (inBytes_ < kPrefix + length) return std::nullopt;
        std::memcpy(buffer.data(), in_.data() + kPrefix, length);
        inBytes_ -= kPrefix + length;
        std::memmove(in_.data(), in_.data() + kPrefix + length, inBytes_);
        return Received{IoStatus::Done, length};
    }

    UniqueFd socket_;
    std::string peer_;
    std::size_t mtu_;
    std::vector<std::byte> in_;
    std::size_t inBytes_ = 0;
    std::vector<std::byte> out_;
    std::size_t outBytes_ = 0, outSent_ = 0;
};

}  // namespace

std::unique_ptr<LinkTransport> streamFramed(UniqueFd socket, std::string peer, std::size_t mtu) {
    return std::make_unique<StreamLink>(std::move(socket), std::move(peer), mtu);
}

}  // namespace marq::link
