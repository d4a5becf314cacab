#include "marq/net/state_config.h"

#include "marq/base/config_table.h"

namespace marq::net {
namespace {

// The device name is a session name on the server and part of an XPath.
std::string deviceNameProblem(const std::string& name) {
    if (name.empty() || name.find_first_of("/\n'\"") != std::string::npos)
        return "must be a non-empty name without / or quotes";
    return {};
}

}  // namespace

const config::Section<StateConfig>& stateSection() {
    using K = config::Keys<StateConfig>;
    static const config::Section<StateConfig> section(
        "state", "This device in the shared game state (below, \"Shared state\").",
        {K::boolean("enabled", &StateConfig::enabled, "Join marq-stated over DDS."),
         K::text("device", &StateConfig::device,
                 "Session name on the server, telemetry key, element id; none: the host name.",
                 deviceNameProblem),
         K::text("group", &StateConfig::group,
                 "Interest group: DDS partition marq.g.GROUP of the device's changes."),
         K::path("offline_directory", &StateConfig::offlineDirectory,
                 "Journal of requests made while no server is reachable (fdatasync); none: "
                 "kept in memory only."),
         K::boolean("telemetry", &StateConfig::telemetry,
                    "Heartbeat, pose and visible markers each frame, best effort."),
         K::text("role", &StateConfig::role,
                 "What the device is (kiosk, handheld, ...), in its heartbeat for the staff "
                 "console.")});
    return section;
}

}  // namespace marq::net
