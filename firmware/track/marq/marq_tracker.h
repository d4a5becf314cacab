#pragma once
// Private to the tracking room: the project's own tracker ("marq").

#include <array>
#include <vector>

#include "marq/track/tracker.h"
#include "quad_detector.h"

namespace marq::track {

/// Luminance-only, integer marker detection (quad_detector.h) behind the
/// tracking interface; the view is read in place whatever its pixel step.
class MarqTracker final : public Tracker {
public:
    explicit MarqTracker(const TrackerConfig& config);

    std::string_view name() const override { return "marq"; }
    std::span<const Detection> detect(const LumaView& view) override;
    std::span<const StageTime> stageTimes() const override { return stageTimes_; }

private:
    TrackerConfig config_;
    std::vector<MarkerFamily> tableFamilies_;  // per detector table
    QuadDetector detector_;
    std::vector<Detection> detections_;
    /// The detector's stages (QuadDetector::StageTimes), then "poses": the
    /// conversion to Detection, the poses and the sort.
    std::array<StageTime, 6> stageTimes_{{{"bookkeeping", 0},
                                          {"threshold", 0},
                                          {"binarize", 0},
                                          {"contours", 0},
                                          {"decode", 0},
                                          {"poses", 0}}};
};

}  // namespace marq::track
