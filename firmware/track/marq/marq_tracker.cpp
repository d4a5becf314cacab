#include "marq_tracker.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "marq/base/clock.h"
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
    out.fullFrameInterval = config.fullFrameInterval;
    out.roiMarginPx = config.roiMarginPx;
    return out;
}

std::vector<CodeTable> tablesOf(const TrackerConfig& config) {
    std::vector<CodeTable> tables;
    for (MarkerFamily family : config.families) {
        if (family != MarkerFamily::Template) tables.push_back(codeTableFor(family));
    }
    return tables;
}

/// The family of each detector table, template markers last.
std::vector<MarkerFamily> tableFamiliesOf(const TrackerConfig& config) {
    std::vector<MarkerFamily> families;
    for (MarkerFamily family : config.families) {
        if (family != MarkerFamily::Template) families.push_back(family);
    }
    families.push_back(MarkerFamily::Template);
    return families;
}

TemplateMatcher templatesOf(const TrackerConfig& config) {
    const bool wanted = std::find(config.families.begin(), config.families.end(),
                                  MarkerFamily::Template) != config.families.end();
    if (wanted != !config.templateFiles.empty())
        throw Error(wanted ? "the template family needs template files (tracker templates)"
                           : "template files given but the template family is not configured");
    std::vector<TemplatePattern> patterns;
    for (const std::string& file : config.templateFiles)
        patterns.push_back(loadTemplatePattern(file));
    return TemplateMatcher(patterns,
                           static_cast<int>(std::lround(config.templateMinConfidence * 65536)));
}

}  // namespace

MarqTracker::MarqTracker(const TrackerConfig& config)
    : config_(config),
      tableFamilies_(tableFamiliesOf(config)),
      detector_(detectorConfigOf(config), tablesOf(config), templatesOf(config)) {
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
    const std::int64_t posesStart = monotonicNs();
    detections_.clear();
    for (const QuadDetection& q : found) {
        Detection d;
        d.family = tableFamilies_[static_cast<std::size_t>(q.table)];
        d.id = q.id;
        for (int c = 0; c < 4; ++c)
            d.corners[c] = Vec2{q.corners[c].x / 256.0, q.corners[c].y / 256.0};
        d.bitErrors = q.bitErrors;
        d.decisionMargin = q.decisionMargin;
        // A template marker's confidence is its correlation, 0..1.
        if (d.family == MarkerFamily::Template) d.decisionMargin = q.confidenceQ16 / 65536.0;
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
    const QuadDetector::StageTimes& time = detector_.counters().time;
    stageTimes_[0].ns = time.bookkeepingNs;
    stageTimes_[1].ns = time.thresholdNs;
    stageTimes_[2].ns = time.binarizeNs;
    stageTimes_[3].ns = time.contoursNs;
    stageTimes_[4].ns = time.decodeNs;
    stageTimes_[5].ns = monotonicNs() - posesStart;
    return detections_;
}

}  // namespace marq::track
