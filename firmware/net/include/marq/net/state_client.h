#pragma once
/// \file
/// The device side of the shared state (thesis 5.6, "C++ Immediate Client
/// API"), over DDS:
///
/// - single-operation API: `client.updateAttribute(xpath, "13")` blocks
///   until the server's reply (or throws after the timeout);
/// - multi-operation API: `Ticket t = client.send(request)` early in the
///   frame, `client.receive(t)` late in the frame — never blocks;
/// - watches: asynchronous (a Notice pushed at once) or synchronous (carried
///   by this session's next reply), with a local replica of what they see;
/// - offline first: a request made while no server is reachable is queued,
///   and journaled when the client has a directory; it is sent the moment a
///   server appears, in order, and the server applies it under the same
///   conditional rules. Request ids never repeat (a boot epoch kept in the
///   directory), so a request sent twice is applied once.
///
/// One StateConnection (a DDS participant) may carry many StateClients
/// (sessions), e.g. simulated clients in a benchmark.
///
/// Structure: the request protocol (ids, `after`, the answered-below floor,
/// resends in id order, the offline journal, the replica) is the
/// transport-free RequestSession (request_session.h). A StateClient owns one
/// and blocks on it; the StateConnection's carrier (state_carrier.h) is its
/// RequestOutbox: over DDS it turns the IDL samples it takes into the
/// session's plain messages (request_messages.h).
///
/// Thread safety: none. One thread owns a connection and its clients; the
/// callbacks run inside poll()/wait calls on that thread.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "marq/net/batch.h"
#include "marq/net/operation.h"
#include "marq/net/request_session.h"
#include "marq/net/state_carrier.h"
#include "marq/net/state_transport.h"

namespace marq::net {

class StateClient;

/// The carrier shared by the clients on it: one DDS participant with the
/// request writer and the reply and notice readers, or another carrier.
class StateConnection {
public:
    /// Over DDS (builds with MARQ_WITH_DDS only).
    explicit StateConnection(const TransportConfig& config);
    /// Over another carrier, which the connection owns from now on.
    explicit StateConnection(std::unique_ptr<StateCarrier> carrier);
    ~StateConnection();
    StateConnection(const StateConnection&) = delete;
    StateConnection& operator=(const StateConnection&) = delete;

    /// A server's request reader is matched (what we send is delivered).
    bool serverReachable() const;
    /// Handles everything that arrived (replies, notices), resends what a
    /// new server has not seen, without blocking.
    void poll();
    /// Waits up to `timeout` for something to arrive, then poll()s.
    void wait(std::chrono::milliseconds timeout);
    /// Blocks until a server is reachable; false on timeout.
    bool waitForServer(std::chrono::milliseconds timeout);

    const std::string& id() const;

    /// Holds back the requests of every client of this connection while it
    /// lives, and writes them as one DDS sample when the last Batch ends: a
    /// frame's requests of many sessions cost one write, and the server
    /// answers a connection with one sample per group commit. poll(),
    /// wait() and blocking calls write what is held, so they never wait on
    /// their own request.
    class Batch {
    public:
        ~Batch();
        Batch(const Batch&) = delete;
        Batch& operator=(const Batch&) = delete;

    private:
        friend class StateConnection;
        explicit Batch(StateCarrier* carrier);
        StateCarrier* carrier_;
    };
    [[nodiscard]] Batch batch();
    /// Writes what a Batch holds now.
    void flush();

private:
    // What a StateClient needs of its connection.
    friend class StateClient;
    RequestOutbox& outbox();
    /// Routes replies and the group's notices to `session` until detach().
    /// Throws marq::Error when a session of that name is already attached.
    void attach(RequestSession& session);
    void detach(const RequestSession& session);
    /// Waits until `group`'s notice writer is matched, at most `timeout`;
    /// false if it is not.
    bool waitForNoticeWriter(const std::string& group, std::chrono::milliseconds timeout);
    /// Why no server is reachable, for a blocking call's error.
    std::string unreachableReason() const;
    /// The device owning this connection's sessions when DDS Security proves
    /// it (its certificate's subject); empty with security off.
    std::string sessionOwner() const;

    std::unique_ptr<StateCarrier> carrier_;
};

/// A multi-operation request (thesis figure 5.7): built, then sent as one
/// batch that the server applies all-or-nothing.
class StateRequest {
public:
    StateRequest& getElement(std::string_view xpath, bool onlyFirst = false);
    StateRequest& getElementExists(std::string_view xpath);
    StateRequest& addElement(std::string_view xpath, std::string_view xml, bool onlyFirst = false);
    StateRequest& addElements(std::string_view xpath, std::string_view xml, bool onlyFirst = false);
    StateRequest& removeElement(std::string_view xpath, bool onlyFirst = false);
    StateRequest& getAttribute(std::string_view xpath, bool onlyFirst = false);
    StateRequest& addAttribute(std::string_view xpath, std::string_view name,
                               std::string_view value, bool onlyFirst = false);
    StateRequest& updateAttribute(std::string_view xpath, std::string_view value,
                                  std::vector<std::string> expected = {}, bool onlyFirst = false);
    StateRequest& removeAttribute(std::string_view xpath, bool onlyFirst = false);
    StateRequest& invokeScript(std::string_view name);
    StateRequest& add(Operation op);

    const std::vector<Operation>& operations() const { return ops_; }
    bool empty() const { return ops_.empty(); }

private:
    std::vector<Operation> ops_;
};

struct ClientOptions {
    /// This session's name; empty: "<hostname>-<pid>-<random>". With an
    /// offline directory the name is kept there and reused. With DDS
    /// Security on, it is the device's own: "DEVICE/NAME", DEVICE being the
    /// certificate's subject (added when missing; docs/state.md,
    /// "Per-device rights").
    std::string session;
    /// The interest group this session's changes are evaluated in.
    std::string group = "default";
    /// Where queued requests are journaled while the server is unreachable;
    /// empty: they are queued in memory only.
    std::filesystem::path offlineDirectory;
    /// Blocking calls give up after this.
    std::chrono::milliseconds timeout{5000};
    /// A request without a reply is sent again once the connection has had
    /// no reply for this long (doubling with each resend, up to 16 times),
    /// or at once when a reply to a later request of the session arrives.
    std::chrono::milliseconds retry{1000};
};

class StateClient {
public:
    using Ticket = std::uint64_t;
    using WatchCallback = marq::net::WatchCallback;

    StateClient(std::shared_ptr<StateConnection> connection, ClientOptions options = {});
    ~StateClient();
    StateClient(const StateClient&) = delete;
    StateClient& operator=(const StateClient&) = delete;

    // Multi-operation API: never blocks. Replies are taken from the network
    // by the connection's poll()/wait() (once per frame, for all sessions).
    /// Sends now, or queues (and journals) while the server is unreachable.
    /// Throws marq::Error if the request cannot be encoded (too large).
    Ticket send(const StateRequest& request);
    /// The result if its reply arrived by the last poll (each result is handed out once).
    std::optional<BatchResult> receive(Ticket ticket);
    /// Blocks until the result is here; throws marq::Error after the timeout.
    BatchResult wait(Ticket ticket);
    /// Results of requests nobody received (replayed offline requests among them).
    std::vector<Completion> takeCompletions();

    // Single-operation API: blocks until the reply.
    BatchResult apply(const StateRequest& request) { return wait(send(request)); }
    Result apply(Operation op);
    Result getElement(std::string_view xpath, bool onlyFirst = false);
    Result getElementExists(std::string_view xpath);
    Result addElement(std::string_view xpath, std::string_view xml, bool onlyFirst = false);
    Result addElements(std::string_view xpath, std::string_view xml, bool onlyFirst = false);
    Result removeElement(std::string_view xpath, bool onlyFirst = false);
    Result getAttribute(std::string_view xpath, bool onlyFirst = false);
    Result addAttribute(std::string_view xpath, std::string_view name, std::string_view value,
                        bool onlyFirst = false);
    Result updateAttribute(std::string_view xpath, std::string_view value,
                           std::vector<std::string> expected = {}, bool onlyFirst = false);
    Result removeAttribute(std::string_view xpath, bool onlyFirst = false);
    /// Registers a Muddleware script (thesis 5.4) under its root's name.
    Result registerScript(std::string_view xml);
    Result invokeScript(std::string_view name);
    /// Fetches this session's synchronous notes without doing anything else.
    void ping();

    /// Registers a watch in this session's group (blocking). `callback` runs
    /// for each change; the current selection is in replica() at once.
    /// Throws marq::Error with the server's message (e.g. InvalidXPath).
    std::uint64_t watch(std::string_view xpath, WatchMode mode, WatchCallback callback);
    void unwatch(std::uint64_t watch);
    /// The last values seen for `xpath` by a watch of this session; nullopt
    /// if none of its watches covers it yet.
    std::optional<std::vector<std::string>> replica(std::string_view xpath) const;

    /// Requests sent or queued whose reply has not arrived.
    std::size_t pending() const;
    const std::string& session() const;
    const std::string& group() const;
    StateConnection& connection();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace marq::net
