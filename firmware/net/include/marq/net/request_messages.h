#pragma once
/// \file
/// What a client session and the state server say to each other, as plain
/// C++ values: the messages of the request protocol (docs/marq-stated.md
/// "Ordering and exactly once") independent of the transport that carries
/// them. The DDS adapters (dds/state_client.cpp, dds/state_server.cpp)
/// translate these to and from the IDL types (idl/marq_state.idl) field by
/// field; a Bluetooth transport would translate them to its own frames. The
/// session (request_session.h) and the server core (state_service.h) only
/// ever see these.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace marq::net {

enum class RequestKind : std::uint8_t {
    Batch = 0,           ///< body: a wire-encoded batch (wire.h)
    RegisterScript = 1,  ///< text: the script's XML
    AddWatch = 2,        ///< text: the XPath; mode: 0 async, 1 sync
    RemoveWatch = 3,     ///< watch: the id
    Ping = 4,            ///< nothing: fetches the session's synchronous notes
};
inline constexpr std::uint8_t kRequestKindCount = 5;

/// One request of a session. The views borrow from the sender and are valid
/// for the call they are passed to only: a receiver copies what it keeps.
struct RequestMessage {
    std::string_view session;
    /// Grows by one per request of the session and never repeats (a boot
    /// epoch in the high 32 bits), so a request sent twice is applied once.
    std::uint64_t id = 0;
    /// The session has the reply of every request below this id and sends
    /// none of them again: the server may forget them (request_ledger.h).
    std::uint64_t answeredBelow = 0;
    /// The session's newest older request still unanswered when this one was
    /// sent (0: none). The server applies this one only after that one.
    std::uint64_t after = 0;
    /// The interest group the change is evaluated in.
    std::string_view group;
    RequestKind kind = RequestKind::Batch;
    std::uint8_t mode = 0;    ///< AddWatch: 0 asynchronous, 1 synchronous
    std::uint64_t watch = 0;  ///< RemoveWatch: the server's watch id
    std::string_view text;    ///< RegisterScript: the XML; AddWatch: the XPath
    std::string_view body;    ///< Batch: the wire-encoded operations
};

/// A synchronous watch's latest values, carried by a reply to its session.
struct NoteMessage {
    std::uint64_t watch = 0;
    std::string group, xpath;
    std::vector<std::string> values;
};

/// The server's answer to one request.
struct ReplyMessage {
    std::string session;
    std::uint64_t id = 0;
    std::uint64_t watch = 0;  ///< AddWatch: the new watch's id
    std::uint64_t seq = 0;    ///< the server's last unit when it replied
    /// Not applied: the request named in `after` has not reached this server
    /// (it was lost with a server that was killed). Send both again, in order.
    bool outOfOrder = false;
    std::string body;  ///< wire-encoded BatchResult (wire.h)
    std::vector<NoteMessage> notes;
};

/// An asynchronous watch's change, published to the whole interest group.
struct NoticeMessage {
    std::string group, xpath;
    std::uint64_t seq = 0;  ///< the server's unit number of the change
    std::vector<std::string> values;
};

/// Group names become transport addresses (DDS partitions): 1-64 letters,
/// digits, '_', '-' or '.', so no wildcards and no separators.
inline bool validGroupName(std::string_view group) {
    if (group.empty() || group.size() > 64) return false;
    for (const char c : group) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                        (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '.';
        if (!ok) return false;
    }
    return true;
}

}  // namespace marq::net
