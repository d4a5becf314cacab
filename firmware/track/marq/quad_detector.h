#pragma once
// Private to the tracking room: the integer hot path of the marq tracker.
// Thresholding, contour following, quad fitting, sub-pixel edge refinement
// and decoding, all on the luminance view in place and in integer /
// fixed-point arithmetic. The stages are free functions in their own files
// (threshold.h, contour.h, quad_fit.h, corner_refine.h, marker_decode.h,
// roi.h) over one DetectorScratch; this class runs them in order and keeps
// what lasts from frame to frame. Everything it needs per frame is
// allocated by prepare(); detect() allocates nothing.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "code_table.h"
#include "contour.h"
#include "detector_scratch.h"
#include "fixed_point.h"
#include "marker_decode.h"
#include "marq/track/luma_view.h"
#include "quad_detection.h"
#include "roi.h"
#include "template_matcher.h"
#include "threshold.h"

namespace marq::track {

class QuadDetector {
public:
    QuadDetector(QuadDetectorConfig config, std::vector<CodeTable> tables,
                 TemplateMatcher templates = {});

    /// Sizes the scratch memory for frames of this size; detect() calls it
    /// when the size changes, so only the first frame (of a size) allocates.
    void prepare(int width, int height);

    /// Markers in the view, valid until the next call. The view must be valid
    /// (non-null, positive size, stride and pixel step that fit).
    std::span<const QuadDetection> detect(const LumaView& view);

    /// Where the last detect()'s time went, nanoseconds of the monotonic
    /// clock, summed over its windows and passes (a window search that
    /// lost a marker is followed by a full pass on the same frame). One
    /// clock read per stage per window: the contour stage includes the
    /// quad fit, since the two alternate per contour over one buffer.
    struct StageTimes {
        /// Region-of-interest windows, the markers kept for the next frame,
        /// the next frame's threshold.
        std::int64_t bookkeepingNs = 0;
        std::int64_t thresholdNs = 0;  ///< tile minimum, maximum and thresholds
        std::int64_t binarizeNs = 0;   ///< dark-pixel bits
        std::int64_t contoursNs = 0;   ///< row scan, contour following, quad fit
        std::int64_t decodeNs = 0;     ///< flat test, refinement, decoding, duplicates
        std::int64_t totalNs = 0;      ///< the whole detect()
    };
    /// Work counters of the last detect(), for tests and benchmarks.
    struct Counters {
        int contours = 0;
        int quads = 0;
        int decoded = 0;
        int windows = 0;        ///< region-of-interest windows searched (0: none)
        bool fullPass = false;  ///< the whole frame was searched
        StageTimes time;
    };
    const Counters& counters() const { return counters_; }
    /// The grey level the next frame thresholds at (Fixed and Automatic).
    int globalThreshold() const { return globalThreshold_.level(); }

private:
    /// Clears this frame's detections and visit marks.
    void startPass();
    /// Thresholds, binarizes and searches one window (the whole frame on a
    /// full pass); contours leaving it are dropped.
    void searchWindow(const LumaView& view, const PixelWindow& window, std::int64_t& clock);
    /// The row scan: contours, their quads into scratch_.candidates
    /// (decoded whenever the buffer fills up).
    void findQuads(const LumaView& view, const PixelWindow& window, std::int64_t& clock);
    /// Flat test, refinement and decoding of scratch_.candidates, in order.
    void decodeCandidates(const LumaView& view);
    /// True when a window search found every marker of the last frame.
    bool searchWindows(const LumaView& view, std::int64_t& clock);
    /// Refines the corners at the marker's own grey levels and stores the
    /// detection.
    void addDetection(const LumaView& view, DecodedQuad& decoded,
                      std::array<fixed::PointQ8, 4>& corners);

    QuadDetectorConfig config_;
    CodeBook book_;
    TemplateMatcher templates_;
    ThresholdParams thresholdParams_;  // from config_; the level per frame
    ContourRules contourRules_;
    DetectorScratch scratch_;
    std::vector<QuadDetection> detections_;
    std::vector<SeenMarker> seen_;      // markers of the last frame
    std::vector<PixelWindow> windows_;  // this frame's search windows
    int framesSinceFullPass_ = 0;
    Counters counters_;
    GlobalThreshold globalThreshold_;
};

}  // namespace marq::track
