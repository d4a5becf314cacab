#include "marq/net/watch.h"

#include <algorithm>
#include <utility>

namespace marq::net {
namespace {

std::vector<std::string> selection(const pugi::xpath_query& query, const StateDocument& doc) {
    pugi::xpath_node_set set = query.evaluate_node_set(doc.dom());
    set.sort();
    std::vector<std::string> values;
    values.reserve(set.size());
    for (const auto& n : set) {
        values.push_back(n.attribute() ? std::string(n.attribute().value()) : nodeXml(n.node()));
    }
    return values;
}

// FNV-1a over length-prefixed values: a 64-bit fingerprint instead of a copy
// of the selection keeps a watch on a large subtree cheap to hold.
std::uint64_t fingerprint(const std::vector<std::string>& values) {
    std::uint64_t h = 1469598103934665603ULL;
    const auto mix = [&h](unsigned char c) {
        h ^= c;
        h *= 1099511628211ULL;
    };
    for (const auto& v : values) {
        for (int shift = 0; shift < 64; shift += 8)
            mix(static_cast<unsigned char>(v.size() >> shift));
        for (const char c : v) mix(static_cast<unsigned char>(c));
    }
    return h;
}

}  // namespace

Result WatchRegistry::add(std::string_view group, std::string_view xpath, const StateDocument& doc,
                          WatchId& id) {
    Watch watch;
    Result compiled = compileXPath(xpath, watch.query);
    if (!compiled.ok()) return compiled;
    watch.id = next_++;
    watch.xpath = xpath;
    watch.fingerprint = fingerprint(selection(watch.query, doc));
    id = watch.id;
    auto it = groups_.find(group);
    if (it == groups_.end()) it = groups_.emplace(std::string(group), std::vector<Watch>{}).first;
    it->second.push_back(std::move(watch));
    return {};
}

bool WatchRegistry::remove(WatchId id) {
    for (auto it = groups_.begin(); it != groups_.end(); ++it) {
        auto& watches = it->second;
        const auto found = std::find_if(watches.begin(), watches.end(),
                                        [id](const Watch& w) { return w.id == id; });
        if (found == watches.end()) continue;
        watches.erase(found);
        if (watches.empty()) groups_.erase(it);
        return true;
    }
    return false;
}

std::vector<Notification> WatchRegistry::evaluate(std::string_view group,
                                                  const StateDocument& doc) {
    std::vector<Notification> fired;
    const auto it = groups_.find(group);
    if (it == groups_.end()) return fired;
    for (Watch& watch : it->second) {
        std::vector<std::string> values = selection(watch.query, doc);
        const std::uint64_t now = fingerprint(values);
        if (now == watch.fingerprint) continue;
        watch.fingerprint = now;
        fired.push_back(Notification{watch.id, it->first, watch.xpath, std::move(values)});
    }
    return fired;
}

std::size_t WatchRegistry::size() const {
    std::size_t n = 0;
    for (const auto& [group, watches] : groups_) n += watches.size();
    return n;
}

}  // namespace marq::net
