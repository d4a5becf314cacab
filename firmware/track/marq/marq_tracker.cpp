#include "marq_tracker.h"

#include <algorithm>
#include <string>

#include "marq/base/error.h"
#include "marq/track/pose.h"

namespace marq::track {
namespace {

QuadDetectorConfig detectorConfigOf(const TrackerConfig& config) {
    QuadDetectorConfig out;
    switch (config.threshold) {
        case TrackerConfig::Threshold::Adaptive: out.threshold = ThresholdMode::Adaptive; break;
        case TrackerConfig::Threshold::Fixed: out.threshold = ThresholdMode::Fixed; break;
        case TrackerConfig::Threshold::Automatic: out.threshold = ThresholdMode::Automatic; break;
    }
    out.fixedThreshold = config.fixedThreshold;
    out.maxBitErrors = config.maxBitErrors;
    return out;
}

std::vector<CodeTable> tablesOf(const TrackerConfig& config) {
    std::vector<CodeTable> tables;
    for (MarkerFamily family : config.families) tables.push_back(codeTableFor(family));
    return tables;
}

}  // namespace

MarqTracker::MarqTracker(const TrackerConfig& config)
    : config_(config), detector_(detectorConfigOf(config), tablesOf(config)) {
    detections_.reserve(256);
}

std::span<const Detection> MarqTracker::detect(const LumaView& view) {
    if (view.pixels == nullptr || view.width < 3 || view.height < 3 || view.pixelStep < 1 ||
        view.pixelStep > 4 || view.stride < view.width * view.pixelStep || view.width > 32767 ||
        view.height > 32767) {
        throw Error("invalid luminance view " + std::to_string(view.width) + "x" +
                    std::to_string(view.height) + " stride " + std::to_string(view.stride) +
                    " pixel step " + std::to_string(view.pixelStep));
    }
    const auto found = detector_.detect(view);
    detections_.clear();
    for (const QuadDetection& q : found) {
        Detection d;
        d.family = config_.families[static_cast<std::size_t>(q.table)];
        d.id = q.id;
        for (int c = 0; c < 4; ++c)
            d.corners[c] = Vec2{q.corners[c].x / 256.0, q.corners[c].y / 256.0};
        d.bitErrors = q.bitErrors;
        d.decisionMargin = q.decisionMargin;
        if (config_.camera && config_.markerSizeM) {
            const PoseEstimate pose = estimateSquarePose(d.corners, *config_.markerSizeM,
                                                         *config_.camera, config_.poseArithmetic);
            if (pose.valid) {
                d.hasPose = true;
                d.markerToCamera = pose.markerToCamera;
                d.reprojectionErrorPx = pose.reprojectionErrorPx;
            }
        }
        detections_.push_back(d);
    }
    std::sort(detections_.begin(), detections_.end(), [](const Detection& a, const Detection& b) {
        return a.family != b.family ? a.family < b.family : a.id < b.id;
    });
    return detections_;
}

}  // namespace marq::track
