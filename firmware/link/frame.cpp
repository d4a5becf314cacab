#include "marq/link/frame.h"

#include "byte_order.h"

namespace marq::link {

using detail::get16;
using detail::get32;
using detail::put16;
using detail::put32;

void encodeHeader(const FrameHeader& header, std::span<std::byte> out) {
    std::byte* p = out.data();
    p[0] = static_cast<std::byte>(kFrameVersion);
    p[1] = static_cast<std::byte>(header.type);
    p[2] = static_cast<std::byte>(header.flags);
    p[3] = std::byte{0};
    put32(p + 4, header.seq);
    put32(p + 8, header.ack);
    put16(p + 12, header.window);
    put16(p + 14, header.payloadBytes);
}

std::optional<FrameHeader> decodeHeader(std::span<const std::byte> frame) {
    if (frame.size() < kFrameHeaderBytes) return std::nullopt;
    const std::byte* p = frame.data();
    if (std::to_integer<std::uint8_t>(p[0]) != kFrameVersion) return std::nullopt;
    const auto type = std::to_integer<std::uint8_t>(p[1]);
    if (type < static_cast<std::uint8_t>(FrameType::Data) ||
        type > static_cast<std::uint8_t>(FrameType::Refuse))
        return std::nullopt;
    const auto flags = std::to_integer<std::uint8_t>(p[2]);
    if ((flags & ~kFlagMore) != 0 || p[3] != std::byte{0}) return std::nullopt;
    FrameHeader h;
    h.type = static_cast<FrameType>(type);
    h.flags = flags;
    h.seq = get32(p + 4);
    h.ack = get32(p + 8);
    h.window = get16(p + 12);
    h.payloadBytes = get16(p + 14);
    if (frame.size() != kFrameHeaderBytes + h.payloadBytes) return std::nullopt;
    // Only Data frames are numbered or fragmented.
    if (h.type != FrameType::Data && (h.seq != 0 || h.flags != 0)) return std::nullopt;
    if (h.type == FrameType::Data && h.seq == 0) return std::nullopt;
    return h;
}

}  // namespace marq::link
