#pragma once
/// \file
/// Opening a link: which handheld's session it carries and where that
/// session stands (docs/gateway.md, "Sessions belong to the handheld").
///
///     handheld                                  gateway
///     Hello{handheld, epoch, upAcked, downDelivered, frameBytes, window} ->
///                                               looks the session up: its
///                                               own table, then what the
///                                               neighbours publish
///     <- Welcome{upDelivered, downNext, window, resumed}  (or Refuse{reason})
///     both attach their LinkEndpoint: the handheld sends again its frames
///     after upDelivered, the gateway numbers its frames from downNext.
///
/// `epoch` names the session's incarnation (the handheld's boot): a Hello
/// with another epoch than the record's starts the session afresh, both
/// sequences from 1. Each of these is one frame (payload up to 96 bytes,
/// below kMinFrameBytes): pure encode/decode, no allocation but the
/// decoded handheld name, any thread.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "marq/link/frame.h"

namespace marq::link {

/// A handheld's name is its device name (certificate CN): up to 64 bytes.
inline constexpr std::size_t kMaxHandheldName = 64;

struct Hello {
    std::string handheld;
    std::uint64_t epoch = 0;
    /// The handheld's last uplink frame a gateway acknowledged.
    std::uint32_t upAcked = 0;
    /// The handheld's last downlink frame delivered.
    std::uint32_t downDelivered = 0;
    std::uint16_t frameBytes = 0;
    std::uint16_t window = 0;
};

struct Welcome {
    /// The gateway's last uplink frame delivered (relayed): the handheld
    /// sends again from the next one.
    std::uint32_t upDelivered = 0;
    /// The gateway's first downlink frame on this link.
    std::uint32_t downNext = 1;
    std::uint16_t window = 0;
    /// The gateway knew the session (its own or a neighbour's record).
    bool resumed = false;
};

struct Refuse {
    std::string reason;  ///< up to 80 bytes
};

using Handshake = std::variant<Hello, Welcome, Refuse>;

/// The frame for `message` into `out` (kMinFrameBytes suffice); returns its
/// length. Throws marq::Error for a handheld name over kMaxHandheldName.
std::size_t encodeHandshake(const Handshake& message, std::span<std::byte> out);

/// The handshake in `frame`, or nullopt when it is none (another type, a
/// bad length, a name that is no device name).
std::optional<Handshake> decodeHandshake(std::span<const std::byte> frame);

/// A device name as certificates carry it: 1-64 letters, digits, '-', '_'.
bool validHandheldName(std::string_view name);

}  // namespace marq::link
