#pragma once
/// \file
/// The link protocol's frame: one datagram on a link transport
/// (link_transport.h), the same for every link type (docs/gateway.md, "The
/// link protocol"). A 16-byte header, little-endian, then the payload:
///
///     offset size field
///          0    1 version (kFrameVersion)
///          1    1 type (FrameType)
///          2    1 flags (kFlagMore: more fragments of this message follow)
///          3    1 reserved, 0
///          4    4 seq: this Data frame's number in its session (0 otherwise)
///          8    4 ack: every Data frame of the peer up to this one was delivered
///         12    2 window: Data frames the sender of this frame accepts beyond `ack`
///         14    2 payload length (the datagram holds exactly header + payload)
///
/// Every frame carries the cumulative acknowledgement, so a stream of data
/// in one direction acknowledges the other without frames of its own.
/// Encoding and decoding are pure functions over caller-owned bytes: no
/// allocation, no state, any thread.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

namespace marq::link {

inline constexpr std::uint8_t kFrameVersion = 1;
inline constexpr std::size_t kFrameHeaderBytes = 16;
/// The smallest frame a transport must carry: header plus 48 bytes of
/// payload. LE L2CAP CoC guarantees an MTU of 23 only, but BlueZ and every
/// phone controller we know negotiate 247 or more; a link offering less is
/// refused when it opens.
inline constexpr std::size_t kMinFrameBytes = kFrameHeaderBytes + 48;
/// The largest frame: the payload length is 16 bits.
inline constexpr std::size_t kMaxFrameBytes = kFrameHeaderBytes + 0xffff;

enum class FrameType : std::uint8_t {
    Data = 1,     ///< a message or one fragment of it
    Ack = 2,      ///< only the header's ack and window
    Hello = 3,    ///< handheld -> gateway: opens or resumes a session (handshake.h)
    Welcome = 4,  ///< gateway -> handheld: the session as the gateway knows it
    Refuse = 5,   ///< gateway -> handheld: no session; the payload says why
};

inline constexpr std::uint8_t kFlagMore = 0x01;

struct FrameHeader {
    FrameType type = FrameType::Data;
    std::uint8_t flags = 0;
    std::uint32_t seq = 0;
    std::uint32_t ack = 0;
    std::uint16_t window = 0;
    std::uint16_t payloadBytes = 0;
};

/// Writes `header` into the first kFrameHeaderBytes of `out` (which must
/// hold them).
void encodeHeader(const FrameHeader& header, std::span<std::byte> out);

/// The header of `frame`, or nullopt when it is not a frame of this
/// version: too short, unknown version or type, reserved bits set, or a
/// payload length other than what the datagram holds.
std::optional<FrameHeader> decodeHeader(std::span<const std::byte> frame);

/// The payload of a frame decodeHeader() accepted.
inline std::span<const std::byte> payloadOf(std::span<const std::byte> frame) {
    return frame.subspan(kFrameHeaderBytes);
}

}  // namespace marq::link
