#include "network_game_state.h"

#include <unistd.h>

#include <map>
#include <utility>

#include "marq/base/error.h"
#include "marq/base/log.h"

namespace marq::exhibit {
namespace {

using Clock = std::chrono::steady_clock;

net::Operation op(net::OpKind kind, std::string xpath, std::string value = {}) {
    net::Operation o;
    o.kind = kind;
    o.xpath = std::move(xpath);
    o.value = std::move(value);
    return o;
}

std::string defaultDevice() {
    char host[64] = "exhibit";
    ::gethostname(host, sizeof host - 1);
    return std::string(host) + "-exhibit";
}

net::ClientOptions clientOptions(const NetworkOptions& o) {
    net::ClientOptions c;
    c.session = o.device.empty() ? defaultDevice() : o.device;
    c.group = o.group;
    c.timeout = o.timeout;
    // No offline journal: what the controller did while offline is pushed
    // again on reconnection from the switches (the physical truth), so a
    // replay of stale operations would only add noise.
    return c;
}

std::vector<std::string> valuesOf(const net::Result& r) {
    return r.ok() ? r.values : std::vector<std::string>{};
}

std::string firstValue(GameStatePort& state, const std::string& xpath) {
    const net::Result r = state.query(op(net::OpKind::GetAttribute, xpath));
    return r.ok() && !r.values.empty() ? r.values.front() : std::string();
}

// "exhibit morse" -> "mode free", "hotspot morse" -> "state closed": what a
// person reading the log wants to see change.
std::map<std::string, std::string> describe(GameStatePort& state) {
    std::map<std::string, std::string> out;
    for (const auto& id :
         valuesOf(state.query(op(net::OpKind::GetAttribute, "/Game/Exhibits/Exhibit/@id")))) {
        const std::string by = firstValue(state, exhibitXPath(id) + "/@modeBy");
        out["exhibit " + id] = "mode " + firstValue(state, exhibitXPath(id) + "/@mode") +
                               (by.empty() ? "" : " (modeBy: " + by + ")");
    }
    for (const auto& id :
         valuesOf(state.query(op(net::OpKind::GetAttribute, "/Game/Hotspots/Hotspot/@id")))) {
        const std::string by = firstValue(state, hotspotXPath(id) + "/@stateBy");
        out["hotspot " + id] = "state " + firstValue(state, hotspotXPath(id) + "/@state") +
                               (by.empty() ? "" : " (stateBy: " + by + ")");
    }
    return out;
}

}  // namespace

NetworkGameState::NetworkGameState(const net::TransportConfig& transport, NetworkOptions options,
                                   const std::filesystem::path& localDirectory)
    : options_(std::move(options)),
      local_(localDirectory),
      connection_(std::make_shared<net::StateConnection>(transport)),
      client_(std::make_unique<net::StateClient>(connection_, clientOptions(options_))) {
    MARQ_LOG(Notice) << "state server: DDS domain " << transport.domain << ", session "
                     << client_->session() << " in group " << options_.group
                     << (transport.security.enabled ? ", with DDS Security" : ", NO DDS Security");
}

NetworkGameState::~NetworkGameState() = default;

const std::string& NetworkGameState::session() const { return client_->session(); }

net::Result NetworkGameState::query(const net::Operation& o) { return local_.query(o); }

net::BatchResult NetworkGameState::change(std::span<const net::Operation> ops) {
    if (!online_) {
        MARQ_LOG(Info) << "state server unreachable: change kept locally, the switches are "
                          "pushed again when it is back";
        return local_.change(ops);
    }
    net::StateRequest request;
    for (const auto& o : ops) request.add(o);
    // The server's state right after this change, in the same unit: the
    // mirror follows it without guessing how notices and replies interleave.
    request.getElement(kExhibitStateXPath);
    net::BatchResult result;
    try {
        const net::StateClient::Ticket ticket = client_->send(request);
        result = client_->wait(ticket);
        lastOrderedTicket_ = ticket;
    } catch (const Error& e) {
        NetworkEvents ignored;
        goOffline(e.what(), ignored);
        return local_.change(ops);
    }
    if (!result.ok()) {
        if (result.failedIndex >= ops.size()) {
            result.results.back().message =
                "the state server has neither /Game/Exhibits nor /Game/Hotspots: " +
                result.results.back().message;
        }
        return result;
    }
    std::vector<std::string> serverParts = std::move(result.results.back().values);
    result.results.pop_back();
    NetworkEvents own;  // the controller logs its own changes
    replaceMirror(serverParts, own);
    return result;
}

void NetworkGameState::goOffline(const std::string& why, NetworkEvents& events) {
    if (online_) {
        MARQ_LOG(Warning) << "state server lost (" << why << "); working from the last known state";
        events.disconnected = true;
    }
    online_ = false;
    fetchTicket_ = 0;
    nextAttempt_ = Clock::now() + std::chrono::seconds(5);
}

bool NetworkGameState::connect(NetworkEvents& events) {
    try {
        if (!watching_) {
            // The watch only says "something changed"; the state itself is
            // then fetched in order with this session's own changes.
            client_->watch(kExhibitStateXPath, net::WatchMode::Async,
                           [this](const std::vector<std::string>&) { refreshWanted_ = true; });
            watching_ = true;
        }
        // The skeleton, made idempotently on the server (each fails harmlessly
        // when it is there): the controller only ever adds below it.
        const net::StateClient::Ticket skeleton[] = {
            client_->send(net::StateRequest().addElement("/", "<Game/>")),
            client_->send(net::StateRequest().addElement("/Game[not(Exhibits)]", "<Exhibits/>")),
            client_->send(net::StateRequest().addElement("/Game[not(Hotspots)]", "<Hotspots/>"))};
        const net::StateClient::Ticket fetch =
            client_->send(net::StateRequest().getElement(kExhibitStateXPath));
        const net::BatchResult state = client_->wait(fetch);
        for (const auto t : skeleton) client_->receive(t);  // answered before `fetch`
        if (!state.ok() && state.status != net::Status::NoMatch)
            throw Error("reading " + std::string(kExhibitStateXPath) + ": " +
                        state.results.back().message);
        if (!state.ok()) {
            MARQ_LOG(Error) << "state server: its document has no /Game root; exhibits "
                               "cannot join it";
        }
        lastOrderedTicket_ = fetch;
        NetworkEvents mirrorEvents;
        replaceMirror(state.ok() ? state.results.back().values : std::vector<std::string>{},
                      mirrorEvents);
        for (auto& line : mirrorEvents.changes) events.changes.push_back(std::move(line));
        events.remoteChange = mirrorEvents.remoteChange;
    } catch (const Error& e) {
        MARQ_LOG(Warning) << "state server matched but not answering (" << e.what()
                          << "); retrying in 5 s";
        nextAttempt_ = Clock::now() + std::chrono::seconds(5);
        return false;
    }
    online_ = true;
    refreshWanted_ = false;
    events.connected = true;
    MARQ_LOG(Notice) << "state server reachable: mirror updated, reconciling the switches";
    return true;
}

NetworkEvents NetworkGameState::poll() {
    NetworkEvents events;
    connection_->poll();
    const bool reachable = connection_->serverReachable();
    if (online_ && !reachable) goOffline("no state server matched on DDS", events);
    if (!online_ && reachable && Clock::now() >= nextAttempt_) connect(events);
    if (!online_) return events;

    if (fetchTicket_ != 0) {
        if (auto r = client_->receive(fetchTicket_)) {
            // Older than a change of ours answered meanwhile: that reply
            // already carried a newer state.
            if (fetchTicket_ > lastOrderedTicket_) {
                lastOrderedTicket_ = fetchTicket_;
                replaceMirror(r->ok() ? r->results.back().values : std::vector<std::string>{},
                              events);
            }
            fetchTicket_ = 0;
        }
    }
    if (refreshWanted_ && fetchTicket_ == 0) {
        refreshWanted_ = false;
        fetchTicket_ = client_->send(net::StateRequest().getElement(kExhibitStateXPath));
    }
    // Requests that timed out while the server was going away stay queued
    // in the client and are answered later: say how they ended.
    for (const auto& c : client_->takeCompletions()) {
        if (c.ticket == fetchTicket_) continue;
        if (!c.result.ok()) {
            MARQ_LOG(Info) << "state server: a late request ended "
                           << net::statusName(c.result.status)
                           << (c.result.results.empty() ? ""
                                                        : ": " + c.result.results.back().message);
        }
    }
    return events;
}

NetworkEvents NetworkGameState::waitForServer(std::chrono::milliseconds timeout) {
    connection_->waitForServer(timeout);
    return poll();
}

bool NetworkGameState::replaceMirror(const std::vector<std::string>& serverParts,
                                     NetworkEvents& events) {
    const net::Result mine = local_.query(op(net::OpKind::GetElement, kExhibitStateXPath));
    if (valuesOf(mine) == serverParts) return false;
    const auto before = describe(local_);

    std::vector<net::Operation> ops;
    if (local_.query(op(net::OpKind::GetElementExists, "/Game")).values.front() != "true")
        ops.push_back(op(net::OpKind::AddElement, "/", "<Game/>"));
    for (const char* part : {"/Game/Exhibits", "/Game/Hotspots"}) {
        if (local_.query(op(net::OpKind::GetElementExists, part)).values.front() == "true")
            ops.push_back(op(net::OpKind::RemoveElement, part));
    }
    std::string xml;
    for (const auto& p : serverParts) xml += p;
    if (!xml.empty()) ops.push_back(op(net::OpKind::AddElements, "/Game", xml));
    const net::BatchResult r = local_.change(ops);
    if (!r.ok())
        throw Error("mirroring the state server locally failed at operation " +
                    std::to_string(r.failedIndex) + ": " + r.results.back().message);

    const auto after = describe(local_);
    for (const auto& [what, now] : after) {
        const auto was = before.find(what);
        if (was == before.end())
            events.changes.push_back(what + ": added, " + now);
        else if (was->second != now)
            events.changes.push_back(what + ": " + was->second + " -> " + now);
    }
    for (const auto& [what, was] : before)
        if (after.count(what) == 0) events.changes.push_back(what + ": removed (was " + was + ")");
    events.remoteChange = true;
    return true;
}

}  // namespace marq::exhibit
