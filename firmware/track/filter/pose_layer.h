#pragma once
// Private to the tracking room: boards and pose smoothing as a layer around
// any backend, so both the marq and the apriltag tracker get them.

#include <memory>
#include <vector>

#include "marq/track/board.h"
#include "marq/track/pose_filter.h"
#include "marq/track/tracker.h"
#include "marq/track/undistortion_map.h"

namespace marq::track {

class PoseLayer final : public Tracker {
public:
    PoseLayer(std::unique_ptr<Tracker> backend, const TrackerConfig& config);

    /// Whether the layer, not the backend, poses the markers: the marq
    /// backend with the undistortion table, a calibration with distortion
    /// and a marker size (the backend then runs without the size).
    static bool posesMarkers(const TrackerConfig& config);

    std::string_view name() const override { return backend_->name(); }
    std::span<const Detection> detect(const LumaView& view) override;
    std::span<const BoardPose> boardPoses() const override { return boardPoses_; }

private:
    std::unique_ptr<Tracker> backend_;
    CameraModel camera_;
    PoseArithmetic arithmetic_;
    std::optional<double> markerSizeM_;  ///< set when the layer poses the markers
    std::optional<UndistortionMap> undistortion_;
    std::vector<BoardEstimator> estimators_;
    std::optional<PoseFilter> filter_;
    std::int64_t frameIntervalNs_ = 0;
    std::int64_t frameTimeNs_ = 0;
    std::vector<Detection> detections_;
    std::vector<BoardPose> boardPoses_;
};

}  // namespace marq::track
