#include "marq/track/tracker.h"

#include <algorithm>
#include <string>

#include "apriltag/apriltag_tracker.h"
#include "filter/pose_layer.h"
#include "marq/base/config_table.h"
#include "marq/base/error.h"
#include "marq/marq_tracker.h"

namespace marq::track {
namespace {

/// createTracker once the boards' template patterns are in the list.
std::unique_ptr<Tracker> createWithPatterns(const TrackerConfig& config) {
    // The ranges of the configuration's tracker section (tracker_config.cpp),
    // for configurations built in code.
    trackerSection().check(config);
    if (config.families.empty()) throw Error("no marker family configured");
    if (config.fixedThreshold < 1 || config.fixedThreshold > 254)
        throw Error("fixed threshold must be 1..254, got " + std::to_string(config.fixedThreshold));
    // With the undistortion table the layer poses the marq backend's markers.
    const bool layerPoses = PoseLayer::posesMarkers(config);
    TrackerConfig backendConfig = config;
    if (layerPoses) backendConfig.markerSizeM.reset();
    std::unique_ptr<Tracker> backend;
    if (config.backend == "apriltag") {
        backend = std::make_unique<AprilTagTracker>(backendConfig);
    } else if (config.backend == "marq") {
        backend = std::make_unique<MarqTracker>(backendConfig);
    } else {
        throw Error("unknown tracker backend '" + config.backend + "' (known: apriltag, marq)");
    }
    // Boards and smoothing work on any backend's detections.
    if (config.boards.empty() && !config.poseFilter.enabled && !layerPoses) return backend;
    return std::make_unique<PoseLayer>(std::move(backend), config);
}

}  // namespace

std::unique_ptr<Tracker> createTracker(const TrackerConfig& config) {
    // Boards may name template markers by pattern file: they join the
    // template list (after the configured ones) and get its indices as ids.
    TrackerConfig withPatterns = config;
    assignPatternIds(withPatterns.boards, withPatterns.templateFiles);
    if (withPatterns.templateFiles.size() > config.templateFiles.size() &&
        std::find(withPatterns.families.begin(), withPatterns.families.end(),
                  MarkerFamily::Template) == withPatterns.families.end())
        withPatterns.families.push_back(MarkerFamily::Template);
    return createWithPatterns(withPatterns);
}

}  // namespace marq::track
