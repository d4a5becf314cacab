#pragma once
/// \file
/// The tracking room's interface: a luminance view in, detections out.
/// Backends are chosen by name: "apriltag" wraps libapriltag, "marq" is the
/// project's own luminance-only, fixed-point tracker.

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "marq/base/camera_model.h"
#include "marq/track/detection.h"
#include "marq/track/luma_view.h"
#include "marq/track/pose.h"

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
    /// Arithmetic of the marq backend's pose estimator (estimateSquarePose).
    PoseArithmetic poseArithmetic = PoseArithmetic::FixedPoint;
};

class Tracker {
public:
    virtual ~Tracker() = default;
    virtual std::string_view name() const = 0;
    /// Detections for this view, valid until the next call. Throws marq::Error
    /// if the view is one the backend cannot read.
    virtual std::span<const Detection> detect(const LumaView& view) = 0;
};

/// Throws marq::Error for an unknown backend or invalid configuration.
std::unique_ptr<Tracker> createTracker(const TrackerConfig& config);

}  // namespace marq::track
