#include "marq/hal/debounce.h"

#include <algorithm>

namespace marq::hal {

Debouncer::Debouncer(std::int64_t periodNs, bool initialLevel)
    : periodNs_(std::max<std::int64_t>(periodNs, 0)),
      stable_(initialLevel),
      candidate_(initialLevel) {}

void Debouncer::reset(bool level) {
    stable_ = candidate_ = level;
    pending_ = false;
}

void Debouncer::edge(LevelSample sample) {
    const std::int64_t t =
        pending_ ? std::max(sample.timestampNs, lastEdgeNs_) : sample.timestampNs;
    if (!pending_) firstEdgeNs_ = t;
    pending_ = true;
    lastEdgeNs_ = t;
    candidate_ = sample.level;
}

std::optional<StateChange> Debouncer::settle(std::int64_t nowNs) {
    if (!pending_ || nowNs - lastEdgeNs_ < periodNs_) return std::nullopt;
    pending_ = false;
    if (candidate_ == stable_) return std::nullopt;  // a glitch: back where it was
    stable_ = candidate_;
    return StateChange{stable_, firstEdgeNs_, lastEdgeNs_ + periodNs_};
}

std::optional<std::int64_t> Debouncer::deadlineNs() const {
    if (!pending_) return std::nullopt;
    return lastEdgeNs_ + periodNs_;
}

std::vector<StateChange> debounceEdges(std::span<const LevelSample> edges, bool initialLevel,
                                       std::int64_t periodNs, std::int64_t endNs) {
    Debouncer debouncer(periodNs, initialLevel);
    std::vector<StateChange> changes;
    for (const LevelSample& e : edges) {
        // Whatever settled before this edge arrived is decided first.
        if (const auto deadline = debouncer.deadlineNs(); deadline && *deadline <= e.timestampNs) {
            if (auto change = debouncer.settle(*deadline)) changes.push_back(*change);
        }
        debouncer.edge(e);
    }
    if (auto change = debouncer.settle(endNs)) changes.push_back(*change);
    return changes;
}

}  // namespace marq::hal
