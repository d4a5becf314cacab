#include "filter/pose_layer.h"

#include <cmath>

#include "marq/base/error.h"

namespace marq::track {

bool PoseLayer::posesMarkers(const TrackerConfig& config) {
    return config.undistortionLut && config.backend == "marq" && config.camera &&
           config.camera->hasDistortion() && config.markerSizeM;
}

PoseLayer::PoseLayer(std::unique_ptr<Tracker> backend, const TrackerConfig& config)
    : backend_(std::move(backend)), arithmetic_(config.poseArithmetic) {
    if (!config.boards.empty() && !config.camera)
        throw Error("boards need a camera calibration (tracker.calibration)");
    if (config.camera) camera_ = *config.camera;
    if (config.undistortionLut && config.camera && config.camera->hasDistortion()) {
        const std::filesystem::path directory =
            config.undistortionCacheDirectory.empty()
                ? UndistortionMap::defaultCacheDirectory()
                : std::filesystem::path(config.undistortionCacheDirectory);
        undistortion_.emplace(UndistortionMap::cached(camera_, directory));
        if (posesMarkers(config)) markerSizeM_ = config.markerSizeM;
    }
    for (const Board& board : config.boards) {
        estimators_.emplace_back(board);
        if (undistortion_) estimators_.back().setUndistortion(&*undistortion_);
    }
    if (config.poseFilter.enabled) {
        if (!(config.frameRateHz > 0 && config.frameRateHz <= 10000))
            throw Error("tracker frame rate must be 0..10000 Hz, got " +
                        std::to_string(config.frameRateHz));
        filter_.emplace(config.poseFilter);
        frameIntervalNs_ = std::llround(1e9 / config.frameRateHz);
    }
    detections_.reserve(256);
    boardPoses_.reserve(estimators_.size());
}

std::span<const Detection> PoseLayer::detect(const LumaView& view) {
    const std::span<const Detection> found = backend_->detect(view);
    detections_.assign(found.begin(), found.end());
    if (markerSizeM_) {
        for (Detection& d : detections_) {
            const PoseEstimate pose =
                estimateSquarePose(d.corners, *markerSizeM_, camera_, arithmetic_, *undistortion_);
            if (pose.valid) {
                d.hasPose = true;
                d.markerToCamera = pose.markerToCamera;
                d.reprojectionErrorPx = pose.reprojectionErrorPx;
            }
        }
    }
    boardPoses_.clear();
    for (std::size_t b = 0; b < estimators_.size(); ++b) {
        BoardPose pose = estimators_[b].estimate(detections_, camera_, arithmetic_);
        pose.board = static_cast<int>(b);
        boardPoses_.push_back(pose);
    }
    if (filter_) {
        // The capture time gives the real step (a dropped frame doubles
        // it); a picture without one is taken as the next at the frame rate.
        frameTimeNs_ = view.timestampNs != LumaView::kNoTimestamp ? view.timestampNs
                                                                  : frameTimeNs_ + frameIntervalNs_;
        filter_->apply(detections_, boardPoses_, frameTimeNs_);
    }
    return detections_;
}

}  // namespace marq::track
