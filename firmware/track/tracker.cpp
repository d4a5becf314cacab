#include "marq/track/tracker.h"

#include <string>

#include "apriltag/apriltag_tracker.h"
#include "marq/base/error.h"

namespace marq::track {

std::string_view familyName(MarkerFamily family) {
    switch (family) {
        case MarkerFamily::Tag36h11: return "tag36h11";
    }
    return "unknown";
}

MarkerFamily parseFamily(std::string_view name) {
    if (name == "tag36h11") return MarkerFamily::Tag36h11;
    throw Error("unknown marker family '" + std::string(name) + "' (known: tag36h11)");
}

std::unique_ptr<Tracker> createTracker(const TrackerConfig& config) {
    if (config.markerSizeM && !(*config.markerSizeM > 0))
        throw Error("marker size must be positive, got " + std::to_string(*config.markerSizeM));
    if (config.maxBitErrors < 0 || config.maxBitErrors > 3)
        throw Error("max bit errors must be 0..3, got " + std::to_string(config.maxBitErrors));
    if (config.threads < 1 || config.threads > 64)
        throw Error("tracker threads must be 1..64, got " + std::to_string(config.threads));
    if (!(config.decimate >= 1.0f && config.decimate <= 8.0f))
        throw Error("tracker decimate must be 1..8, got " + std::to_string(config.decimate));
    if (config.families.empty()) throw Error("no marker family configured");
    if (config.backend == "apriltag") return std::make_unique<AprilTagTracker>(config);
    throw Error("unknown tracker backend '" + config.backend + "' (known: apriltag)");
}

}  // namespace marq::track
