// The One Euro pose filter: less jitter at rest, bounded lag on fast motion,
// no stale state for markers that come back, no allocation per frame.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>
#include <vector>

#include "marq/base/error.h"
#include "marq/synth/board.h"
#include "marq/synth/camera_path.h"
#include "marq/track/pose_filter.h"
#include "marq/track/tracker.h"
#include "support/alloc_counter.h"

namespace {

using marq::Pose;
using marq::Vec3;

double angleDeg(const marq::Mat3& a, const marq::Mat3& b) {
    return Eigen::AngleAxisd(a.transpose() * b).angle() * 180 / std::numbers::pi;
}

/// Six 5 cm markers, a 640x480 camera 40 cm away, sensor noise.
struct Scene {
    marq::synth::BoardLayout layout;
    marq::CameraModel camera{640, 480, 600, 600, 319.5, 239.5, {}};
    Scene() {
        std::vector<int> ids;
        for (int i = 0; i < 6; ++i) ids.push_back(4 * i + 3);
        layout = marq::synth::gridBoardLayout(0.05, ids, 3);
    }
    marq::track::TrackerConfig config(bool filtered) const {
        marq::track::TrackerConfig c;
        c.camera = camera;
        c.markerSizeM = layout.markerSizeM;
        c.poseFilter.enabled = filtered;
        c.frameRateHz = 30;
        return c;
    }
};

struct Spread {
    double translationMm = 0, rotationDeg = 0;
};

/// RMS deviation of each marker's pose from its mean over the frames.
Spread jitterOf(const std::map<int, std::vector<Pose>>& poses) {
    double t2 = 0, r2 = 0;
    int n = 0;
    for (const auto& [id, list] : poses) {
        Vec3 mean = Vec3::Zero();
        for (const Pose& p : list) mean += p.t;
        mean /= static_cast<double>(list.size());
        for (const Pose& p : list) {
            t2 += (p.t - mean).squaredNorm();
            r2 += std::pow(angleDeg(p.R, list.front().R), 2);
            ++n;
        }
    }
    return {std::sqrt(t2 / n) * 1000, std::sqrt(r2 / n)};
}

TEST(PoseFilter, ReducesJitterOnAStaticView) {
    const Scene scene;
    const marq::synth::BoardTexture texture(scene.layout);
    marq::synth::Effects effects;
    effects.noiseSigma = 6;
    std::vector<float> scratch;
    std::vector<std::uint8_t> luma;
    const Pose view = marq::synth::lookAt(Vec3(0.10, -0.15, 0.40), Vec3(0, 0, 0), 0.2);
    auto raw = marq::track::createTracker(scene.config(false));
    auto smooth = marq::track::createTracker(scene.config(true));
    std::map<int, std::vector<Pose>> rawPoses, smoothPoses;
    const int frames = 60, settle = 15;  // the filter starts at the first pose
    for (int f = 0; f < frames; ++f) {
        marq::synth::renderBoardView(texture, scene.camera, view, 1, effects, 500 + f, scratch,
                                     luma);
        const marq::track::LumaView v{luma.data(), 640, 480, 640, 1};
        for (const auto& d : raw->detect(v))
            if (f >= settle) rawPoses[d.id].push_back(d.markerToCamera);
        for (const auto& d : smooth->detect(v))
            if (f >= settle) smoothPoses[d.id].push_back(d.markerToCamera);
    }
    ASSERT_EQ(rawPoses.size(), 6u);
    ASSERT_EQ(smoothPoses.size(), 6u);
    const Spread before = jitterOf(rawPoses), after = jitterOf(smoothPoses);
    std::printf(
        "static jitter: %.3f mm / %.4f deg unfiltered, %.3f mm / %.4f deg filtered "
        "(x%.1f / x%.1f)\n",
        before.translationMm, before.rotationDeg, after.translationMm, after.rotationDeg,
        before.translationMm / after.translationMm, before.rotationDeg / after.rotationDeg);
    EXPECT_LT(after.translationMm, before.translationMm / 3);
    EXPECT_LT(after.rotationDeg, before.rotationDeg / 3);
}

TEST(PoseFilter, FollowsFastMotionWithBoundedLag) {
    const Scene scene;
    const marq::synth::BoardTexture texture(scene.layout);
    marq::synth::Effects effects;
    effects.noiseSigma = 3;
    std::vector<float> scratch;
    std::vector<std::uint8_t> luma;
    marq::track::Board board;
    board.family = marq::track::MarkerFamily::Tag36h11;
    for (const auto& m : scene.layout.markers) {
        marq::track::BoardMarker marker{m.id, {}};
        const auto corners = marq::markerCornersInMarkerFrame(scene.layout.markerSizeM);
        for (int c = 0; c < 4; ++c) marker.corners[c] = m.centre + corners[c];
        board.markers.push_back(marker);
    }
    auto rawConfig = scene.config(false), smoothConfig = scene.config(true);
    rawConfig.boards = smoothConfig.boards = {board};
    auto raw = marq::track::createTracker(rawConfig);
    auto smooth = marq::track::createTracker(smoothConfig);
    double boardRaw = 0, boardSmooth = 0, boardSmoothDeg = 0, boardRawDeg = 0, lagOverRaw = 0;
    // The camera sweeps sideways at 0.6 m/s (2 cm per frame at 30 Hz).
    const int frames = 24;
    double worstRaw = 0, worstRawDeg = 0, worstSmooth = 0, worstSmoothDeg = 0;
    int compared = 0;
    for (int f = 0; f < frames; ++f) {
        const double x = -0.24 + 0.02 * f;
        const Pose boardToCamera = marq::synth::lookAt(Vec3(x, -0.12, 0.40), Vec3(x, 0, 0), 0.1);
        marq::synth::renderBoardView(texture, scene.camera, boardToCamera, 1, effects, 900 + f,
                                     scratch, luma);
        const marq::track::LumaView v{luma.data(), 640, 480, 640, 1};
        auto errorOf = [&](const marq::track::Detection& d, double* deg) {
            for (const auto& m : scene.layout.markers) {
                if (m.id != d.id) continue;
                const Pose truth{boardToCamera.R, boardToCamera.apply(m.centre)};
                if (deg != nullptr) *deg = angleDeg(truth.R, d.markerToCamera.R);
                return (d.markerToCamera.t - truth.t).norm();
            }
            return 1.0;
        };
        for (const auto& d : raw->detect(v)) {
            double deg = 0;
            worstRaw = std::max(worstRaw, errorOf(d, &deg));
            worstRawDeg = std::max(worstRawDeg, deg);
        }
        for (const auto& d : smooth->detect(v)) {
            double deg = 0;
            worstSmooth = std::max(worstSmooth, errorOf(d, &deg));
            worstSmoothDeg = std::max(worstSmoothDeg, deg);
            ++compared;
        }
        const auto& rawBoard = raw->boardPoses()[0];
        const auto& smoothBoard = smooth->boardPoses()[0];
        ASSERT_TRUE(rawBoard.valid && smoothBoard.valid) << f;
        boardRaw = std::max(boardRaw, (rawBoard.boardToCamera.t - boardToCamera.t).norm());
        boardSmooth = std::max(boardSmooth, (smoothBoard.boardToCamera.t - boardToCamera.t).norm());
        boardSmoothDeg =
            std::max(boardSmoothDeg, angleDeg(smoothBoard.boardToCamera.R, boardToCamera.R));
        const double rawError = (rawBoard.boardToCamera.t - boardToCamera.t).norm();
        lagOverRaw =
            std::max(lagOverRaw, (smoothBoard.boardToCamera.t - boardToCamera.t).norm() - rawError);
        boardRawDeg = std::max(boardRawDeg, angleDeg(rawBoard.boardToCamera.R, boardToCamera.R));
    }
    std::printf(
        "0.6 m/s sweep, board: worst error %.2f mm / %.3f deg unfiltered, %.2f mm / "
        "%.3f deg filtered, at most %.2f mm more than unfiltered\n",
        boardRaw * 1000, boardRawDeg, boardSmooth * 1000, boardSmoothDeg, lagOverRaw * 1000);
    // Steady-state lag of the One Euro filter is about 1 / (2 pi beta) m =
    // 1.6 mm at beta 100 (a plain low-pass at min_cutoff 1 Hz would trail
    // by v / (2 pi) = 95 mm): in no frame is the filtered board more than
    // 2 mm further from the truth than the unfiltered one.
    EXPECT_LT(lagOverRaw, 0.002);
    EXPECT_LE(boardSmoothDeg, boardRawDeg);
    std::printf(
        "0.6 m/s sweep: worst error %.2f mm / %.3f deg unfiltered, %.2f mm / %.3f deg "
        "filtered (%d poses)\n",
        worstRaw * 1000, worstRawDeg, worstSmooth * 1000, worstSmoothDeg, compared);
    EXPECT_GT(compared, 4 * frames);
    // Single markers: the same lag on top of their own error (their
    // rotation is not bounded here: near the picture's edge the raw pose
    // flips between the planar ambiguity's solutions, 9 degrees apart).
    EXPECT_LT(worstSmooth, worstRaw + 0.004);
}

marq::track::Detection detectionAt(int id, const Vec3& t) {
    marq::track::Detection d;
    d.id = id;
    d.hasPose = true;
    d.markerToCamera = {marq::Mat3::Identity(), t};
    return d;
}

TEST(PoseFilter, MarkerThatReturnsStartsAfresh) {
    marq::track::OneEuroConfig config;
    config.enabled = true;
    marq::track::PoseFilter filter(config);
    std::vector<marq::track::Detection> frame;
    std::int64_t time = 0;
    const std::int64_t step = 33'333'333;
    for (int f = 0; f < 10; ++f) {
        frame = {detectionAt(5, Vec3(0, 0, 0.5)), detectionAt(6, Vec3(0.1, 0, 0.5))};
        filter.apply(frame, {}, time += step);
    }
    // Marker 5 is gone for a frame, then reappears 20 cm away; marker 6
    // jumps without a gap and is smoothed.
    frame = {detectionAt(6, Vec3(0.1, 0, 0.5))};
    filter.apply(frame, {}, time += step);
    frame = {detectionAt(5, Vec3(0.2, 0, 0.5)), detectionAt(6, Vec3(0.3, 0, 0.5))};
    filter.apply(frame, {}, time += step);
    EXPECT_EQ(frame[0].markerToCamera.t, Vec3(0.2, 0, 0.5));
    EXPECT_LT(frame[1].markerToCamera.t.x(), 0.3);
    EXPECT_GT(frame[1].markerToCamera.t.x(), 0.1);

    // Boards are tracked apart from markers of the same number.
    std::vector<marq::track::BoardPose> boards(1);
    boards[0].board = 5;
    boards[0].valid = true;
    boards[0].boardToCamera = {marq::Mat3::Identity(), Vec3(-1, 0, 2)};
    filter.apply({}, boards, time += step);
    EXPECT_EQ(boards[0].boardToCamera.t, Vec3(-1, 0, 2));

    // Time going backwards (a replay restarting) forgets everything.
    frame = {detectionAt(6, Vec3(0.5, 0, 0.5))};
    filter.apply(frame, {}, step);
    EXPECT_EQ(frame[0].markerToCamera.t, Vec3(0.5, 0, 0.5));
}

TEST(PoseFilter, MarkersSharingAnIdKeepTracksOfTheirOwn) {
    // One pattern on two faces of a cube, 20 cm apart, both moving 1 cm a
    // frame in x. Each pose continues its own track: smoothed, it stays
    // within a few cm of its raw value instead of being reset to the other
    // marker's, or dragged 20 cm towards it.
    marq::track::OneEuroConfig config;
    config.enabled = true;
    marq::track::PoseFilter filter(config);
    std::vector<marq::track::Detection> frame;
    std::int64_t time = 0;
    const std::int64_t step = 33'333'333;
    for (int f = 0; f < 12; ++f) {
        const double x = 0.01 * f;
        // The order within a frame alternates, as a detector's may.
        frame = {detectionAt(0, Vec3(x, 0, 0.5)), detectionAt(0, Vec3(x + 0.2, 0, 0.5))};
        if (f % 2 == 1) std::swap(frame[0], frame[1]);
        filter.apply(frame, {}, time += step);
    }
    const double last = 0.11;
    const auto& [left, right] = frame[0].markerToCamera.t.x() < frame[1].markerToCamera.t.x()
                                    ? std::pair{frame[0], frame[1]}
                                    : std::pair{frame[1], frame[0]};
    EXPECT_NEAR(left.markerToCamera.t.x(), last, 0.03);
    EXPECT_NEAR(right.markerToCamera.t.x(), last + 0.2, 0.03);
    // Smoothed, not passed through: a track reset each frame would give the
    // raw value exactly.
    EXPECT_NE(left.markerToCamera.t.x(), last);
}

TEST(PoseFilter, AllocatesNothingPerFrame) {
    marq::track::OneEuroConfig config;
    config.enabled = true;
    marq::track::PoseFilter filter(config, 8);
    std::vector<marq::track::Detection> frame(10);
    for (int i = 0; i < 10; ++i) frame[static_cast<std::size_t>(i)] = detectionAt(i, Vec3(0, 0, 1));
    filter.apply(frame, {}, 1);
    marq::test::startCountingAllocations();
    for (int f = 2; f < 50; ++f) {
        // Ids come and go (more than the capacity: the extra pass unfiltered).
        for (int i = 0; i < 10; ++i)
            frame[static_cast<std::size_t>(i)] =
                detectionAt((i + f / 7) % 13, Vec3(0.01 * f, 0, 1));
        filter.apply(frame, {}, f * 33'000'000LL);
    }
    EXPECT_EQ(marq::test::stopCountingAllocations(), 0);
}

TEST(PoseFilter, RejectsBadParameters) {
    marq::track::OneEuroConfig config;
    config.minCutoffHz = 0;
    EXPECT_THROW(marq::track::PoseFilter{config}, marq::Error);
    config.minCutoffHz = 1;
    config.beta = -1;
    EXPECT_THROW(marq::track::PoseFilter{config}, marq::Error);
}

}  // namespace
