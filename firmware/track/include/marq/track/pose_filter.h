#pragma once
/// \file
/// Temporal smoothing of poses against jitter: the One Euro filter (Casiez,
/// Roussel, Vogel, CHI 2012), a low-pass whose cut-off rises with speed, so
/// a still marker is smoothed hard and a moving one follows without lag.

#include <cstdint>
#include <span>
#include <vector>

#include "marq/base/geometry.h"
#include "marq/track/board.h"
#include "marq/track/detection.h"

namespace marq::track {

struct OneEuroConfig {
    bool enabled = false;
    double minCutoffHz = 1.0;  ///< cut-off at rest: lower = less jitter, more lag when slow
    /// Cut-off increase per unit of speed: per m/s for the translation, per
    /// 1/s of the unit quaternion's rate (about half the angular rate in
    /// rad/s) for the rotation. On steady motion the lag is about
    /// 1 / (2 pi beta) metres whatever the speed (1.6 mm at 100).
    double beta = 100.0;
    double derivativeCutoffHz = 1.0;  ///< smoothing of the speed estimate
};

/// One pose filter per marker (family and id) and per board. A marker or
/// board that was missing in the previous call starts afresh, so a marker
/// that returns elsewhere is not dragged from where it left. Holds up to
/// `capacity` tracks (allocated in the constructor); beyond that, new ids
/// pass unfiltered.
class PoseFilter {
public:
    explicit PoseFilter(const OneEuroConfig& config, std::size_t capacity = 256);

    /// Smooths the poses in place (detections with hasPose, valid boards).
    /// `timestampNs` is the frame's time; it must increase between calls
    /// (a repeated or older time resets every track).
    void apply(std::span<Detection> detections, std::span<BoardPose> boards,
               std::int64_t timestampNs);

    /// Forgets every track.
    void reset();

private:
    struct Track {
        int kind = 0;  // family + 1, or 0 for a board
        int id = 0;
        std::uint64_t lastCall = 0;
        int samples = 0;
        Vec3 t = Vec3::Zero(), dt = Vec3::Zero();
        Eigen::Vector4d q = Eigen::Vector4d::Zero(), dq = Eigen::Vector4d::Zero();
    };
    void smooth(int kind, int id, Pose& pose, double dtS);

    OneEuroConfig config_;
    std::size_t capacity_;
    std::vector<Track> tracks_;
    std::uint64_t call_ = 0;
    std::int64_t lastTimestampNs_ = 0;
};

}  // namespace marq::track
