#pragma once
/// \file
/// The tracking room's interface: a luminance view in, detections out.
/// Backends are chosen by name: "apriltag" wraps libapriltag, "marq" is the
/// project's own luminance-only, fixed-point tracker.

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "marq/base/camera_model.h"
#include "marq/track/board.h"
#include "marq/track/detection.h"
#include "marq/track/luma_view.h"
#include "marq/track/pose.h"
#include "marq/track/pose_filter.h"

namespace marq::config {
template <typename S>
class Section;
}  // namespace marq::config

namespace marq::track {

struct TrackerConfig {
    std::string backend = "marq";
    std::vector<MarkerFamily> families{MarkerFamily::Tag36h11};
    int maxBitErrors = 2;
    /// Edge length of the marker's black square, metres; poses need it and a camera.
    std::optional<double> markerSizeM;
    std::optional<CameraModel> camera;
    float decimate = 1.0f;  ///< quad search on a decimated image (speed vs. small markers)
    int threads = 1;
    /// How the marq backend separates dark from light (the apriltag backend
    /// always thresholds adaptively).
    enum class Threshold {
        Adaptive,  ///< local: midpoint of each neighbourhood's min and max
        Fixed,     ///< fixedThreshold everywhere
        Automatic  ///< thesis heuristic: from the last marker's grey levels, random while lost
    };
    Threshold threshold = Threshold::Adaptive;
    int fixedThreshold = 100;  ///< grey level, 1..254
    /// marq backend, region-of-interest tracking: frames after one with
    /// markers search windows around them first; the whole frame is searched
    /// at least every fullFrameInterval frames (new markers show up within
    /// that many frames) and whenever a window lost its marker. 1 = off.
    int fullFrameInterval = 1;
    int roiMarginPx = 16;  ///< least motion allowed between frames, pixels
    /// marq backend: classic ARToolKit template markers (.patt files; family
    /// MarkerFamily::Template, id = index in this list), matched by
    /// correlation in all four rotations, accepted from this confidence on.
    std::vector<std::string> templateFiles;
    double templateMinConfidence = 0.75;
    /// Arithmetic of the marq backend's pose estimator (estimateSquarePose).
    PoseArithmetic poseArithmetic = PoseArithmetic::FixedPoint;
    /// Multi-marker boards (board.h), each posed per frame from all its
    /// visible corners; needs `camera`. Results: Tracker::boardPoses().
    std::vector<Board> boards;
    /// One Euro smoothing of marker and board poses (pose_filter.h).
    OneEuroConfig poseFilter;
    /// The filter's time step for views without a capture time
    /// (LumaView::timestampNs); views with one use the real step.
    double frameRateHz = 30;
    /// marq backend: undistort the refined corners through a lookup table
    /// (undistortion_map.h) cached in undistortionCacheDirectory (empty:
    /// UndistortionMap::defaultCacheDirectory()) instead of iteratively.
    bool undistortionLut = false;
    std::string undistortionCacheDirectory;
};

/// Time one stage of a backend's detect() took, on the monotonic clock.
struct StageTime {
    std::string_view stage;  ///< a name that lives as long as the program
    std::int64_t ns = 0;
};

class Tracker {
public:
    virtual ~Tracker() = default;
    virtual std::string_view name() const = 0;
    /// Detections for this view, valid until the next call. Throws marq::Error
    /// if the view is one the backend cannot read.
    virtual std::span<const Detection> detect(const LumaView& view) = 0;
    /// One entry per TrackerConfig::boards, in order, for the last detect()
    /// (invalid where the board was not seen); valid until the next call.
    virtual std::span<const BoardPose> boardPoses() const { return {}; }
    /// Where the last detect()'s time went, stage by stage in the order they
    /// run (together nearly the whole call); valid until the next call, reading
    /// it allocates nothing. Empty for backends that do not measure it
    /// (apriltag); the marq backend's stages: docs/tracker.md.
    virtual std::span<const StageTime> stageTimes() const { return {}; }
};

/// The table of the configuration's `tracker:` section (keys, ranges, units,
/// docs; marq/base/config_table.h). Built on first use; immutable after.
const config::Section<TrackerConfig>& trackerSection();

/// Throws marq::Error for an unknown backend or invalid configuration.
std::unique_ptr<Tracker> createTracker(const TrackerConfig& config);

}  // namespace marq::track
