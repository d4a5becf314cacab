#include "marq/link/handshake.h"

#include <cstring>

#include "byte_order.h"
#include "marq/base/error.h"

namespace marq::link {

using detail::get16;
using detail::get32;
using detail::get64;
using detail::put16;
using detail::put32;
using detail::put64;

namespace {

constexpr std::size_t kMaxReason = 80;
// Hello: epoch 8, upAcked 4, downDelivered 4, frameBytes 2, window 2, name length 1, name.
constexpr std::size_t kHelloFixed = 21;
// Welcome: upDelivered 4, downNext 4, window 2, resumed 1.
constexpr std::size_t kWelcomeBytes = 11;

std::size_t finish(FrameType type, std::size_t payload, std::span<std::byte> out) {
    FrameHeader h;
    h.type = type;
    h.payloadBytes = static_cast<std::uint16_t>(payload);
    encodeHeader(h, out);
    return kFrameHeaderBytes + payload;
}

std::size_t encodeOne(const Hello& m, std::span<std::byte> out) {
    if (!validHandheldName(m.handheld))
        throw Error("link: '" + m.handheld.substr(0, 80) +
                    "' is not a handheld name (1-64 letters, digits, '-', '_')");
    std::byte* p = out.data() + kFrameHeaderBytes;
    put64(p, m.epoch);
    put32(p + 8, m.upAcked);
    put32(p + 12, m.downDelivered);
    put16(p + 16, m.frameBytes);
    put16(p + 18, m.window);
    p[20] = static_cast<std::byte>(m.handheld.size());
    std::memcpy(p + kHelloFixed, m.handheld.data(), m.handheld.size());
    return finish(FrameType::Hello, kHelloFixed + m.handheld.size(), out);
}

std::size_t encodeOne(const Welcome& m, std::span<std::byte> out) {
    std::byte* p = out.data() + kFrameHeaderBytes;
    put32(p, m.upDelivered);
    put32(p + 4, m.downNext);
    put16(p + 8, m.window);
    p[10] = static_cast<std::byte>(m.resumed ? 1 : 0);
    return finish(FrameType::Welcome, kWelcomeBytes, out);
}

std::size_t encodeOne(const Refuse& m, std::span<std::byte> out) {
    const std::size_t n = std::min(m.reason.size(), kMaxReason);
    std::memcpy(out.data() + kFrameHeaderBytes, m.reason.data(), n);
    return finish(FrameType::Refuse, n, out);
}

std::optional<Handshake> decodeHello(std::span<const std::byte> p) {
    if (p.size() < kHelloFixed) return std::nullopt;
    const std::size_t nameBytes = std::to_integer<std::size_t>(p[20]);
    if (p.size() != kHelloFixed + nameBytes) return std::nullopt;
    Hello m;
    m.epoch = get64(p.data());
    m.upAcked = get32(p.data() + 8);
    m.downDelivered = get32(p.data() + 12);
    m.frameBytes = get16(p.data() + 16);
    m.window = get16(p.data() + 18);
    m.handheld.assign(reinterpret_cast<const char*>(p.data() + kHelloFixed), nameBytes);
    if (!validHandheldName(m.handheld)) return std::nullopt;
    return m;
}

std::optional<Handshake> decodeWelcome(std::span<const std::byte> p) {
    if (p.size() != kWelcomeBytes) return std::nullopt;
    const auto resumed = std::to_integer<std::uint8_t>(p[10]);
    if (resumed > 1) return std::nullopt;
    Welcome m;
    m.upDelivered = get32(p.data());
    m.downNext = get32(p.data() + 4);
    m.window = get16(p.data() + 8);
    m.resumed = resumed == 1;
    if (m.downNext == 0) return std::nullopt;
    return m;
}

}  // namespace

bool validHandheldName(std::string_view name) {
    if (name.empty() || name.size() > kMaxHandheldName) return false;
    for (const char c : name) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                        (c >= '0' && c <= '9') || c == '-' || c == '_';
        if (!ok) return false;
    }
    return true;
}

std::size_t encodeHandshake(const Handshake& message, std::span<std::byte> out) {
    return std::visit([&](const auto& m) { return encodeOne(m, out); }, message);
}

std::optional<Handshake> decodeHandshake(std::span<const std::byte> frame) {
    const std::optional<FrameHeader> h = decodeHeader(frame);
    if (!h) return std::nullopt;
    const std::span<const std::byte> p = payloadOf(frame);
    switch (h->type) {
        case FrameType::Hello: return decodeHello(p);
        case FrameType::Welcome: return decodeWelcome(p);
        case FrameType::Refuse:
            if (p.size() > kMaxReason) return std::nullopt;
            return Refuse{std::string(reinterpret_cast<const char*>(p.data()), p.size())};
        default: return std::nullopt;
    }
}

}  // namespace marq::link
