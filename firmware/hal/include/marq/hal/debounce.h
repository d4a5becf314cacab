#pragma once
/// \file
/// Software debounce for switch and button inputs. libgpiod 1.6 (Debian 12)
/// has no debounce, and a mechanical contact bounces for a few milliseconds,
/// so the project filters the edges itself, the same way on every backend.
///
/// The rule: a new level counts once the line has stayed at it, with no
/// further edge, for the debounce period. A bounce (several edges within the
/// period) therefore gives one state change, reported one period after its
/// last edge; a glitch that returns to the old level gives none.
///
/// Pure logic on timestamps (nanoseconds, one monotonic clock): the GPIO
/// code feeds it kernel edge events, the tests feed it recorded sequences.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace marq::hal {

/// The level a line read at an edge (logical: active-low already applied).
struct LevelSample {
    std::int64_t timestampNs = 0;
    bool level = false;
};

/// A debounced state change.
struct StateChange {
    bool level = false;
    /// The first edge of the burst that led to it: when the contact moved.
    std::int64_t firstEdgeNs = 0;
    /// When the level had been stable for the period: when it was accepted.
    std::int64_t settledNs = 0;
};

class Debouncer {
public:
    /// `periodNs` 0 passes every level change through at once.
    Debouncer(std::int64_t periodNs, bool initialLevel);

    /// Forgets pending edges and takes `level` as the stable state (the
    /// level read when the line is requested).
    void reset(bool level);
    /// An edge event. Timestamps earlier than the previous edge are taken
    /// as equal to it (events from one line arrive in order).
    void edge(LevelSample sample);
    /// The change that has settled by `nowNs`, if any; at most one per call.
    std::optional<StateChange> settle(std::int64_t nowNs);
    /// When the pending burst settles, if one is pending: the caller's
    /// poll timeout.
    std::optional<std::int64_t> deadlineNs() const;

    bool stableLevel() const { return stable_; }
    std::int64_t periodNs() const { return periodNs_; }

private:
    std::int64_t periodNs_;
    bool stable_;
    bool candidate_;
    bool pending_ = false;
    std::int64_t firstEdgeNs_ = 0;
    std::int64_t lastEdgeNs_ = 0;
};

/// The debounced changes of a whole recorded edge sequence, as settled by
/// `endNs` (e.g. the end of the recording).
std::vector<StateChange> debounceEdges(std::span<const LevelSample> edges, bool initialLevel,
                                       std::int64_t periodNs, std::int64_t endNs);

}  // namespace marq::hal
