#pragma once
/// \file
/// Compact binary encoding of operations, batches and results: what travels
/// over the network and what the journal stores. Layout (little endian):
///
///     message   = tag:u8 version:u8 body           tag 'O', 'B' or 'R'; version 1
///     operation = kind:u8 flags:u8 xpath:str name:str value:str expected:list
///     batch     = count:u32 operation*count
///     result    = status:u8 affected:u32 message:str values:list
///     str       = length:u32 byte*length           list = count:u32 str*count
///
/// Decoding trusts nothing: every length is checked against what is left and
/// against the bounds below, unknown kinds and trailing bytes are rejected.
/// Errors throw marq::Error naming the byte offset and what was expected.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "marq/net/batch.h"
#include "marq/net/operation.h"

namespace marq::net {

/// No network message is larger; bigger input is refused before anything is
/// allocated for it.
inline constexpr std::size_t kMaxMessageBytes = std::size_t{1} << 20;
/// Most strings in a list (expected values, results) or operations in a batch.
inline constexpr std::size_t kMaxListItems = 4096;

struct WireLimits {
    std::size_t bytes = kMaxMessageBytes;
    std::size_t items = kMaxListItems;
};
/// For messages from the network.
inline constexpr WireLimits kNetworkLimits{};
/// For journal records: what a unit changed can exceed one message (a batch
/// of scripts expands into many operations), and the journal is our own file.
inline constexpr WireLimits kJournalLimits{std::size_t{64} << 20, std::size_t{1} << 20};

/// Throw marq::Error when the encoding would exceed the limits.
std::string encodeOperation(const Operation& op);
std::string encodeBatch(std::span<const Operation> ops, WireLimits limits = kNetworkLimits);
std::string encodeResult(const Result& result);

/// A batch's outcome (tag 'S'): status:u8 failedIndex:u32 count:u32 result*count.
std::string encodeBatchResult(const BatchResult& batch);
BatchResult decodeBatchResult(std::string_view bytes);

/// Who asked for a journaled unit: the client session and its request id, so
/// a request sent again after a crash or an offline period is recognised and
/// not applied twice; when (wall clock), so sessions idle for long are
/// forgotten the same way before and after a restart; and the client's
/// `answeredBelow` floor, so the store can forget the ids of requests the
/// client will never send again.
/// Journal payload = [tag] (batch | script registration);
/// tag = 'V' 1 session:str id:u64 unixMs:i64 answeredBelow:u64
/// (older journals: 'U' without the floor, 'T' without the time either).
struct RequestTag {
    std::string session;
    std::uint64_t request = 0;
    /// Milliseconds since 1970 when the unit was applied; 0: unknown (a 'T' tag).
    std::int64_t unixMs = 0;
    /// Every request of the session below this id had its reply when this
    /// one was sent; the client sends none of them again.
    std::uint64_t answeredBelow = 0;
    bool operator==(const RequestTag&) const = default;
};
std::string encodeRequestTag(const RequestTag& tag);
/// If `bytes` starts with a request tag, decodes it into `tag` and returns
/// its size; 0 when there is none. Throws marq::Error on a damaged tag.
std::size_t decodeRequestTag(std::string_view bytes, RequestTag& tag);

/// A journaled script registration (tag 'M' 1 xml:str): replayed on
/// recovery, so a script registered before a crash can be invoked after it.
std::string encodeScriptRegistration(std::string_view xml);
/// True and `xml` filled if `bytes` is a script registration.
bool decodeScriptRegistration(std::string_view bytes, std::string& xml);

Operation decodeOperation(std::string_view bytes);
std::vector<Operation> decodeBatch(std::string_view bytes, WireLimits limits = kNetworkLimits);
Result decodeResult(std::string_view bytes);

}  // namespace marq::net
