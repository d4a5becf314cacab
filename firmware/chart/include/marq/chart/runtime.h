#pragma once
/// \file
/// Running charts: a Runtime holds any number of chart instances (sessions),
/// the data model engines they share (one ECMAScript heap for all), their
/// event queues and the delayed events of <send delay>. It runs the W3C
/// algorithm (SCXML 1.0 appendix D) one macrostep at a time; sessions are
/// data on one loop, not threads.
///
/// Time is the runtime's clock in milliseconds, moved by the owner:
/// advanceTo() delivers the delayed events that are due. A real-time owner
/// calls advanceTo(now) from a timer at nextDeadline(); `marq chart run`
/// jumps the clock to each deadline (virtual time).
///
/// Thread safety: none; one thread owns a Runtime and everything in it.
/// Allocation: starting sessions and processing events allocate.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "marq/chart/chart.h"
#include "marq/chart/data_model.h"

namespace marq::chart {

/// One <log> line.
struct LogEntry {
    std::string session;  ///< the session's _name
    std::string label;
    std::string text;
};

class Runtime {
public:
    Runtime();
    ~Runtime();
    Runtime(const Runtime&) = delete;
    Runtime& operator=(const Runtime&) = delete;

    /// Creates a session of `chart`; it starts on the next run(). Returns
    /// its _sessionid. `name` is its _name (the chart's name when empty).
    std::string start(const Chart& chart, const std::string& name = {});
    /// Queues an external event for a session (ignored once it finished).
    void send(const std::string& sessionId, Event event);
    /// Processes every session until none has anything to do now.
    void run();
    /// When the next delayed event is due, if any.
    std::optional<std::int64_t> nextDeadline() const;
    /// Moves the clock to `ms` (never back) and queues the delayed events
    /// due by then, in order of their deadlines.
    void advanceTo(std::int64_t ms);
    std::int64_t now() const;

    /// Whether the session reached a top-level final state (or was never
    /// started; unknown ids count as finished).
    bool finished(const std::string& sessionId) const;
    /// The session's active states in document order (its last
    /// configuration once it finished).
    std::vector<std::string> configuration(const std::string& sessionId) const;
    /// Number of sessions alive, invoked children included.
    std::size_t sessionCount() const;

    const std::vector<LogEntry>& log() const;
    /// Every error.execution and error.communication raised, with its
    /// file:line and reason.
    const std::vector<std::string>& errors() const;
    /// Bytes held by the ECMAScript heap (0 before any ECMAScript session).
    std::size_t dataModelHeapBytes() const;

    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
};

}  // namespace marq::chart
