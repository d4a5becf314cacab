// The One Euro pose filter (pose_filter.h). Translation and rotation
// (as a unit quaternion) each get one speed-adaptive cut-off from the norm of
// their speed, so all axes lag alike.

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "marq/base/error.h"
#include "marq/track/pose_filter.h"

namespace marq::track {
namespace {

/// Smoothing factor of a first-order low-pass at `cutoffHz` for a step of dtS.
double alphaOf(double cutoffHz, double dtS) {
    const double tau = 1.0 / (2 * std::numbers::pi * cutoffHz);
    return 1.0 / (1.0 + tau / dtS);
}

}  // namespace

PoseFilter::PoseFilter(const OneEuroConfig& config, std::size_t capacity)
    : config_(config), capacity_(capacity) {
    if (!(config.minCutoffHz > 0) || !(config.derivativeCutoffHz > 0) || !(config.beta >= 0)) {
        throw Error(
            "pose filter: min_cutoff and d_cutoff must be positive and beta not negative "
            "(got " +
            std::to_string(config.minCutoffHz) + ", " + std::to_string(config.derivativeCutoffHz) +
            ", " + std::to_string(config.beta) + ")");
    }
    tracks_.reserve(capacity);
}

void PoseFilter::reset() {
    tracks_.clear();
    call_ = 0;
}

void PoseFilter::apply(std::span<Detection> detections, std::span<BoardPose> boards,
                       std::int64_t timestampNs) {
    if (call_ > 0 && timestampNs <= lastTimestampNs_) reset();
    ++call_;
    const double dtS = static_cast<double>(timestampNs - lastTimestampNs_) * 1e-9;
    lastTimestampNs_ = timestampNs;
    for (Detection& d : detections) {
        if (d.hasPose) smooth(static_cast<int>(d.family) + 1, d.id, d.markerToCamera, dtS);
    }
    for (BoardPose& b : boards) {
        if (b.valid) smooth(0, b.board, b.boardToCamera, dtS);
    }
}

void PoseFilter::smooth(int kind, int id, Pose& pose, double dtS) {
    // Several markers may share an id (one pattern on every face of a
    // cube): each pose continues the nearest track of its id that no other
    // pose of this call has taken.
    Track* track = nullptr;
    double nearest = std::numeric_limits<double>::infinity();
    for (Track& candidate : tracks_) {
        if (candidate.kind != kind || candidate.id != id || candidate.lastCall == call_) continue;
        const double distance = (candidate.t - pose.t).squaredNorm();
        if (distance < nearest) {
            nearest = distance;
            track = &candidate;
        }
    }
    const Eigen::Quaterniond rotation(pose.R);
    Eigen::Vector4d q = rotation.coeffs();
    // Missing in the previous call (or never seen): start afresh from here.
    if (track == nullptr || track->lastCall + 1 != call_) {
        if (track == nullptr) {
            // Reuse the slot of a track that has gone, else take a new one.
            for (Track& candidate : tracks_) {
                if (candidate.lastCall + 1 < call_) {
                    track = &candidate;
                    break;
                }
            }
            if (track == nullptr) {
                if (tracks_.size() >= capacity_) return;
                track = &tracks_.emplace_back();
            }
        }
        *track = Track{kind, id, call_, 1, pose.t, Vec3::Zero(), q, Eigen::Vector4d::Zero()};
        return;
    }
    track->lastCall = call_;
    // The same rotation as the last estimate's sign, so the average is too.
    if (q.dot(track->q) < 0) q = -q;
    // The first speed is taken as measured: a marker that appears while
    // moving would otherwise look still and trail for several frames.
    const double aD = track->samples++ == 1 ? 1.0 : alphaOf(config_.derivativeCutoffHz, dtS);

    const Vec3 tSpeed = (pose.t - track->t) / dtS;
    track->dt = track->dt + aD * (tSpeed - track->dt);
    const double aT = alphaOf(config_.minCutoffHz + config_.beta * track->dt.norm(), dtS);
    track->t = track->t + aT * (pose.t - track->t);

    const Eigen::Vector4d qSpeed = (q - track->q) / dtS;
    track->dq = track->dq + aD * (qSpeed - track->dq);
    const double aR = alphaOf(config_.minCutoffHz + config_.beta * track->dq.norm(), dtS);
    track->q = (track->q + aR * (q - track->q)).normalized();

    pose.t = track->t;
    pose.R = Eigen::Quaterniond(track->q).toRotationMatrix();
}

}  // namespace marq::track
