#pragma once
// Private to the tracking room: the marq detector's first stage, dark and
// light. Per window of the picture, the tiles' thresholds, then one bit per
// pixel (DetectorScratch::darkBits). Integer only; allocates nothing.

#include <cstdint>
#include <span>

#include "detector_scratch.h"
#include "marq/track/luma_view.h"
#include "quad_detection.h"

namespace marq::track {

struct ThresholdParams {
    ThresholdMode mode = ThresholdMode::Adaptive;
    int tileShift = 3;
    int minContrast = 20;
    int darkEighths = 3;
    int globalThreshold = 100;  ///< Fixed and Automatic: the grey level of this frame
};

/// Thresholds of the window's tiles (scratch.threshold, and tileMin in
/// adaptive mode), from the tiles' min and max over the window grown by a
/// tile, so they equal a full pass's. The window lies on tile boundaries.
void computeTileThresholds(const LumaView& view, const PixelWindow& window,
                           const ThresholdParams& params, DetectorScratch& scratch);

/// Dark-pixel bits of the window's pixels (scratch.darkBits), from its tile
/// thresholds.
void binarizeWindow(const LumaView& view, const PixelWindow& window, const ThresholdParams& params,
                    DetectorScratch& scratch);

/// Fixed and Automatic: the grey level the next frame thresholds at, from
/// the markers of this one (Automatic, the thesis' heuristic) or a random
/// search while there are none.
class GlobalThreshold {
public:
    GlobalThreshold(int fixedThreshold, std::uint32_t randomSeed)
        : level_(fixedThreshold), random_(randomSeed | 1U) {}
    void afterFrame(ThresholdMode mode, int fixedThreshold,
                    std::span<const QuadDetection> detections);
    int level() const { return level_; }

private:
    int level_;
    std::uint32_t random_;
};

}  // namespace marq::track
