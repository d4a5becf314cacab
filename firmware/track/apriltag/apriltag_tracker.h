#pragma once
// Private to the tracking room: the libapriltag backend.

#include <cstdint>
#include <vector>

#include "marq/track/tracker.h"

struct apriltag_detector;
struct apriltag_family;

namespace marq::track {

/// Wraps libapriltag 3 (the reference the project's own tracker is measured
/// against). The luminance plane is handed to libapriltag in place.
class AprilTagTracker final : public Tracker {
public:
    explicit AprilTagTracker(const TrackerConfig& config);
    ~AprilTagTracker() override;
    AprilTagTracker(const AprilTagTracker&) = delete;
    AprilTagTracker& operator=(const AprilTagTracker&) = delete;

    std::string_view name() const override { return "apriltag"; }
    std::span<const Detection> detect(const LumaView& view) override;

private:
    TrackerConfig config_;
    apriltag_detector* detector_ = nullptr;
    std::vector<std::pair<MarkerFamily, apriltag_family*>> families_;
    std::vector<Detection> detections_;
    std::vector<std::uint8_t> packed_;  // luminance of packed formats, gathered
};

}  // namespace marq::track
