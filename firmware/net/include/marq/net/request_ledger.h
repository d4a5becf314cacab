#pragma once
/// \file
/// Which requests of one client session were handled, exactly. A client
/// numbers its session's requests upwards and may have several in flight; a
/// server killed mid-way loses some of them, and the client's resends can
/// reach the restarted server in any order. A high-water mark ("everything
/// at or below the highest id seen was applied") then takes a lost request
/// for a duplicate and drops it. So the ledger keeps the handled ids
/// themselves, and forgets only those below the floor the client sends with
/// every request: the ids it already has answers for and never sends again.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <set>

namespace marq::net {

class RequestLedger {
public:
    /// A client keeps far fewer requests in flight; past this the oldest ids
    /// are dropped (raising the floor), so a misbehaving client cannot grow
    /// the server's memory without bound.
    static constexpr std::size_t kMaxIds = 4096;

    /// True when `request` was handled or lies below the floor.
    bool contains(std::uint64_t request) const {
        return request < floor_ || ids_.count(request) != 0;
    }
    /// Records a handled request. Returns false when the ledger was full
    /// and had to drop its oldest id to take it.
    bool add(std::uint64_t request) {
        highest_ = std::max(highest_, request);
        if (request < floor_) return true;
        ids_.insert(request);
        if (ids_.size() <= kMaxIds) return true;
        raiseFloor(*ids_.begin() + 1);
        return false;
    }
    /// The client has every reply below `answeredBelow`: forget those ids.
    void raiseFloor(std::uint64_t answeredBelow) {
        if (answeredBelow <= floor_) return;
        floor_ = answeredBelow;
        ids_.erase(ids_.begin(), ids_.lower_bound(floor_));
    }

    std::uint64_t floor() const { return floor_; }
    /// Handled ids at or above the floor, ascending.
    const std::set<std::uint64_t>& ids() const { return ids_; }
    /// The highest id ever added (0: none).
    std::uint64_t highest() const { return highest_; }

private:
    std::uint64_t floor_ = 0;
    std::uint64_t highest_ = 0;
    std::set<std::uint64_t> ids_;
};

}  // namespace marq::net
