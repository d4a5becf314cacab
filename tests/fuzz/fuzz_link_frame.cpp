// The link protocol's receiving side (link/frame.cpp, link/handshake.cpp,
// link/link_endpoint.cpp): what a gateway or a handheld reads from a radio.
// The input is a run of datagrams, each a 2-byte little-endian length and
// that many bytes. Each datagram is decoded as a handshake, and the whole run
// is fed to one endpoint as the frames of its link: reassembly, duplicates,
// gaps, acks of frames never sent, oversized messages. A handshake that
// decodes must encode and decode to the same; a delivered message must fit
// the endpoint's limit; the endpoint may close the link but nothing else.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "marq/base/error.h"
#include "marq/link/handshake.h"
#include "marq/link/link_endpoint.h"

namespace {

using marq::link::IoStatus;

/// A link whose peer sends the fuzz input's datagrams, and which takes
/// whatever the endpoint sends.
class ScriptedLink final : public marq::link::LinkTransport {
public:
    explicit ScriptedLink(std::span<const std::uint8_t> input) : input_(input) {}
    std::size_t mtu() const override { return marq::link::kUnixDefaultMtu; }
    int fd() const override { return -1; }
    IoStatus send(std::span<const std::byte> /*frame*/) override { return IoStatus::Done; }
    marq::link::Received receive(std::span<std::byte> buffer) override {
        if (input_.size() < 2) return {IoStatus::Closed, 0};
        const std::size_t length = input_[0] | (std::size_t{input_[1]} << 8);
        const std::size_t bytes = std::min({length, input_.size() - 2, buffer.size()});
        std::copy_n(reinterpret_cast<const std::byte*>(input_.data() + 2), bytes, buffer.data());
        input_ = input_.subspan(2 + bytes);
        return {IoStatus::Done, bytes};
    }
    const std::string& peer() const override { return peer_; }

private:
    std::span<const std::uint8_t> input_;
    std::string peer_ = "fuzz";
};

class CheckedSink final : public marq::link::MessageSink {
public:
    explicit CheckedSink(std::size_t limit) : limit_(limit) {}
    void onMessage(std::span<const std::byte> message) override {
        if (message.size() > limit_) __builtin_trap();
    }

private:
    std::size_t limit_;
};

void checkHandshakes(std::span<const std::uint8_t> input) {
    std::vector<std::byte> out(marq::link::kMinFrameBytes * 4);
    while (input.size() >= 2) {
        const std::size_t length =
            std::min<std::size_t>(input[0] | (std::size_t{input[1]} << 8), input.size() - 2);
        const auto frame = std::as_bytes(input.subspan(2, length));
        input = input.subspan(2 + length);
        const auto decoded = marq::link::decodeHandshake(frame);
        if (!decoded) continue;
        const std::size_t used = marq::link::encodeHandshake(*decoded, out);
        const auto again = marq::link::decodeHandshake(std::span(out).first(used));
        if (!again || again->index() != decoded->index()) __builtin_trap();
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::span<const std::uint8_t> input(data, size);
    checkHandshakes(input);
    marq::link::LinkEndpoint endpoint;
    ScriptedLink link(input);
    if (!endpoint.attach(link, 0)) __builtin_trap();
    CheckedSink sink(endpoint.maxMessageBytes());
    // A message of ours in flight, so acks from the peer have something to
    // acknowledge (or to be refused for).
    const std::vector<std::byte> message(1200, std::byte{0x5a});
    (void)endpoint.send(message);
    while (endpoint.attached() && endpoint.pump(sink) != IoStatus::Closed) {
    }
    return 0;
}
