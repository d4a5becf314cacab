#include "venue_link.h"

#include "marq/base/error.h"
#include "marq/base/log.h"

namespace marq::console {
namespace {

net::ClientOptions clientOptions(const VenueOptions& o) {
    net::ClientOptions c;
    c.session = o.session;
    c.group = o.group;
    c.timeout = o.timeout;
    // No offline journal: a staff action is made now or refused, never
    // replayed minutes later when nobody expects the exhibit to move.
    return c;
}

std::string exhibitXPath(const std::string& id) {
    return "/Game/Exhibits/Exhibit[@id='" + id + "']";
}

}  // namespace

VenueLink::VenueLink(const net::TransportConfig& transport, VenueOptions options, EventHub& events)
    : options_(std::move(options)),
      events_(events),
      connection_(std::make_shared<net::StateConnection>(transport)),
      client_(std::make_unique<net::StateClient>(connection_, clientOptions(options_))),
      telemetry_(transport),
      model_(options_.staleAfter) {
    MARQ_LOG(Notice) << "state server: DDS domain " << transport.domain << ", session "
                     << client_->session() << " in group " << options_.group
                     << (transport.security.enabled ? ", with DDS Security" : ", NO DDS Security");
    publish();
}

VenueLink::~VenueLink() {
    const std::lock_guard lock(mutex_);
    for (auto& a : queue_)
        if (a->wantsAnswer) a->done.set_value({503, "the console is stopping"});
}

ActionOutcome VenueLink::setMode(const ModeChange& change) {
    auto action = std::make_shared<Action>();
    action->change = change;
    action->wantsAnswer = true;
    std::future<ActionOutcome> answer = action->done.get_future();
    {
        const std::lock_guard lock(mutex_);
        queue_.push_back(action);
    }
    // The owning thread answers within its timeout plus one pass.
    if (answer.wait_for(options_.timeout + std::chrono::seconds(2)) != std::future_status::ready)
        return {503, "the state server did not answer in time; the change may still be applied"};
    return answer.get();
}

void VenueLink::record(const std::string& user, const std::string& action) {
    auto a = std::make_shared<Action>();
    a->change.user = user;
    a->change.mode = action;
    const std::lock_guard lock(mutex_);
    queue_.push_back(std::move(a));
}

void VenueLink::connect() {
    try {
        client_->watch(kConsoleStateXPath, net::WatchMode::Async,
                       [this](const std::vector<std::string>&) { refreshWanted_ = true; });
        // The audit log's element, made idempotently (fails harmlessly when
        // it exists, or while no exhibit controller has made /Game yet).
        client_->send(net::StateRequest().addElement("/Game[not(Audit)]", "<Audit/>"));
        const auto ticket = client_->send(net::StateRequest().getElement(kConsoleStateXPath));
        takeState(client_->wait(ticket));
        lastOrdered_ = ticket;
        online_ = true;
        MARQ_LOG(Notice) << "state server reachable: " << model_.exhibits().size() << " exhibits";
    } catch (const Error& e) {
        MARQ_LOG(Warning) << "state server matched but not answering (" << e.what()
                          << "); retrying in 2 s";
        nextConnect_ = Clock::now() + std::chrono::seconds(2);
    }
}

void VenueLink::takeState(const net::BatchResult& result) {
    std::vector<std::string> parts;
    if (result.ok()) parts = result.results.back().values;
    if (model_.setState(parts)) changed_ = true;
}

void VenueLink::recordEvent(const std::string& user, const std::string& action,
                            const std::string& target, const std::string& value,
                            const std::string& result) {
    if (!online_) {
        MARQ_LOG(Warning) << "audit: state server unreachable, not kept in the state: " << user
                          << " " << action << " " << target << " " << value << ": " << result;
        return;
    }
    client_->send(net::StateRequest().addElement("/Game[not(Audit)]", "<Audit/>"));
    client_->send(net::StateRequest().addElement(
        "/Game/Audit", auditEntryXml({utcNow(), user, action, target, value, result})));
    client_->send(net::StateRequest().removeElement("/Game/Audit/Entry[position() <= last() - " +
                                                    std::to_string(options_.auditKept) + "]"));
}

void VenueLink::applyMode(Action& action) {
    const ModeChange& c = action.change;
    const auto answer = [&](ActionOutcome outcome) {
        MARQ_LOG(Notice) << "console: " << c.user << " set " << c.exhibit << " to " << c.mode
                         << ": " << (outcome.status == 200 ? "done" : outcome.message);
        if (outcome.status != 503)
            recordEvent(c.user, "mode", c.exhibit, c.mode,
                        outcome.status == 200 ? "ok" : "refused: " + outcome.message);
        action.done.set_value(std::move(outcome));
    };
    if (!online_) return answer({503, "the state server is unreachable; nothing was changed"});
    if (!model_.knowsExhibit(c.exhibit)) return answer({404, "no exhibit '" + c.exhibit + "'"});
    if (!model_.inGame(c.exhibit))
        return answer({409, "exhibit '" + c.exhibit +
                                "' is switched off at its staff switch; switch it on first"});
    client_->send(net::StateRequest().addElement("/Game[not(Audit)]", "<Audit/>"));
    net::StateRequest request;
    request.updateAttribute(exhibitXPath(c.exhibit) + "/@mode", c.mode)
        .updateAttribute(exhibitXPath(c.exhibit) + "/@modeBy", "staff " + c.user + " (console)")
        .addElement("/Game/Audit",
                    auditEntryXml({utcNow(), c.user, "mode", c.exhibit, c.mode, "ok"}))
        .getElement(kConsoleStateXPath);
    net::BatchResult result;
    try {
        const auto ticket = client_->send(request);
        result = client_->wait(ticket);
        lastOrdered_ = ticket;
    } catch (const Error& e) {
        action.done.set_value({503, std::string("the state server did not answer: ") + e.what() +
                                        " (the change may still be applied)"});
        return;
    }
    if (!result.ok()) {
        const std::string why = result.results.empty() ? std::string(net::statusName(result.status))
                                                       : result.results.back().message;
        return answer({result.status == net::Status::NoMatch ? 409 : 500,
                       "the state server refused the change: " + why});
    }
    takeState(result);
    MARQ_LOG(Notice) << "console: " << c.user << " set " << c.exhibit << " to " << c.mode;
    client_->send(net::StateRequest().removeElement("/Game/Audit/Entry[position() <= last() - " +
                                                    std::to_string(options_.auditKept) + "]"));
    action.done.set_value({200, {}});
}

void VenueLink::step(std::chrono::milliseconds wait) {
    connection_->wait(wait);
    const Clock::time_point now = Clock::now();
    const bool reachable = connection_->serverReachable();
    if (online_ && !reachable) {
        MARQ_LOG(Warning) << "state server lost: staff actions are refused until it is back";
        online_ = false;
        fetchTicket_ = 0;
        changed_ = true;
    }
    if (!online_ && reachable && now >= nextConnect_) {
        connect();
        changed_ = true;
    }
    if (online_) {
        if (fetchTicket_ != 0) {
            if (auto r = client_->receive(fetchTicket_)) {
                if (fetchTicket_ > lastOrdered_) {  // not older than a change of ours
                    lastOrdered_ = fetchTicket_;
                    takeState(*r);
                }
                fetchTicket_ = 0;
            }
        }
        if (refreshWanted_ && fetchTicket_ == 0) {
            refreshWanted_ = false;
            fetchTicket_ = client_->send(net::StateRequest().getElement(kConsoleStateXPath));
        }
        for (const auto& done : client_->takeCompletions()) {
            // Audit trimming finds nothing most of the time; the rest is news.
            if (!done.result.ok() && done.result.status != net::Status::NoMatch) {
                MARQ_LOG(Warning) << "state server: a console request ended "
                                  << net::statusName(done.result.status);
            }
        }
    }
    for (const auto& h : telemetry_.takeHeartbeats()) {
        model_.heartbeat(h, now);
        changed_ = true;
    }
    for (const auto& m : telemetry_.takeMarkers()) model_.markers(m);
    for (const auto& name : model_.newlyStale(now)) {
        MARQ_LOG(Warning) << "device " << name << ": no heartbeat for "
                          << options_.staleAfter.count() << " ms (stale)";
        changed_ = true;
    }

    std::deque<std::shared_ptr<Action>> actions;
    {
        const std::lock_guard lock(mutex_);
        actions.swap(queue_);
    }
    for (auto& a : actions) {
        if (a->wantsAnswer)
            applyMode(*a);
        else
            recordEvent(a->change.user, a->change.mode, "", "", "ok");
    }
    if (changed_ || now - lastPublish_ >= std::chrono::milliseconds(500)) publish();
}

void VenueLink::publish() {
    const Clock::time_point now = Clock::now();
    events_.publish(model_.json(now, online_));
    lastPublish_ = now;
    changed_ = false;
}

void VenueLink::run(const std::function<bool()>& stop, const std::function<void()>& tick) {
    while (!stop()) {
        step(std::chrono::milliseconds(50));
        tick();
    }
}

}  // namespace marq::console
