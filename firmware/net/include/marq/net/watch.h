#pragma once
/// \file
/// Watches ("watchdogs", thesis 5.3.1): an XPath observed on behalf of a client,
/// registered within an interest group. After a modification made by a client
/// of group G, only G's watches are evaluated, so the cost grows with the size
/// of the group, not with every watch on the server. A watch fires when what
/// its XPath selects (the selected subtrees and attribute values) differs from
/// what it saw last time it was evaluated; each firing yields one Notification.
///
/// Changes made from other groups are not seen until a change in the watch's
/// own group makes it look again; the notification then carries the current
/// state, so the watcher is never left with a stale picture.
///
/// Delivery of notifications (DDS) is a later step; StateStore queues them.

#include <cstdint>
#include <map>
#include <pugixml.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "marq/net/operation.h"
#include "marq/net/state_document.h"

namespace marq::net {

using WatchId = std::uint64_t;

struct Notification {
    WatchId watch = 0;
    std::string group;
    std::string xpath;
    /// What the XPath selects now: XML of each element, the value of each
    /// attribute; empty when the watched nodes are gone.
    std::vector<std::string> values;
};

class WatchRegistry {
public:
    /// Registers a watch whose baseline is `doc` as it is now. InvalidXPath
    /// if `xpath` does not compile; `id` is set on success.
    Result add(std::string_view group, std::string_view xpath, const StateDocument& doc,
               WatchId& id);
    bool remove(WatchId id);
    /// Evaluates the watches of `group` and returns those that fired, in
    /// registration order.
    std::vector<Notification> evaluate(std::string_view group, const StateDocument& doc);
    std::size_t size() const;

private:
    struct Watch {
        WatchId id = 0;
        std::string xpath;
        pugi::xpath_query query;
        std::uint64_t fingerprint = 0;  ///< hash of the selection last seen
    };
    std::map<std::string, std::vector<Watch>, std::less<>> groups_;
    WatchId next_ = 1;
};

}  // namespace marq::net
