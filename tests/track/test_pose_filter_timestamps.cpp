// The pose filter is paced by each frame's capture time: a dropped frame
// doubles the step, and the filter's smoothing and speed-driven cut-off
// follow the real step (checked against the One Euro recursion). Replaying a
// raw recording hands the tracker the recorded times; views without a time
// fall back to tracker.frame_rate.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <optional>
#include <vector>

#include "marq/app/frame_loop.h"
#include "marq/capture/frame_pool.h"
#include "marq/capture/raw_recording.h"
#include "marq/synth/board.h"
#include "marq/synth/camera_path.h"
#include "marq/track/tracker.h"
#include "support/scratch_dir.h"

namespace {

using marq::Pose;
using marq::Vec3;

constexpr std::int64_t kFrameNs = 33'333'333;  // 30 Hz
constexpr int kMarkerId = 7;

/// One 6 cm marker sweeping sideways at 0.3 m/s, 40 cm from the camera.
struct Sweep {
    marq::synth::BoardLayout layout;
    marq::CameraModel camera{640, 480, 600, 600, 319.5, 239.5, {}};
    std::optional<marq::synth::BoardTexture> texture;
    std::vector<float> scratch;

    Sweep() {
        layout = marq::synth::gridBoardLayout(0.06, {kMarkerId}, 1);
        layout.paperWidthM = layout.paperHeightM = 0.12;
        texture.emplace(layout);
    }
    /// The picture at time `ns`.
    void render(std::int64_t ns, std::vector<std::uint8_t>& luma) {
        const double x = -0.05 + 0.3 * static_cast<double>(ns) * 1e-9;
        const Pose boardToCamera = marq::synth::lookAt(Vec3(x, -0.05, 0.40), Vec3(x, 0, 0), 0.1);
        marq::synth::Effects effects;
        effects.noiseSigma = 2;
        marq::synth::renderBoardView(*texture, camera, boardToCamera, 1, effects,
                                     static_cast<std::uint64_t>(ns), scratch, luma);
    }
    marq::track::TrackerConfig config(bool filtered) const {
        marq::track::TrackerConfig c;
        c.camera = camera;
        c.markerSizeM = layout.markerSizeM;
        c.poseFilter.enabled = filtered;
        c.poseFilter.minCutoffHz = 1.0;
        c.poseFilter.beta = 20.0;  // a speed-driven cut-off, so a wrong step shows twice
        c.poseFilter.derivativeCutoffHz = 1.0;
        c.frameRateHz = 30;
        return c;
    }
};

/// Capture times with dropped frames: after frame 3 one is lost (the step
/// doubles), after frame 6 two are (it triples).
std::vector<std::int64_t> irregularTimes() {
    std::vector<std::int64_t> times;
    for (int slot : {0, 1, 2, 3, 5, 6, 9, 10, 11}) times.push_back(slot * kFrameNs);
    return times;
}

double alphaOf(double cutoffHz, double dtS) {
    const double tau = 1.0 / (2 * std::numbers::pi * cutoffHz);
    return 1.0 / (1.0 + tau / dtS);
}

/// The One Euro recursion on the translation (pose_filter.h), from the
/// unfiltered poses and the steps it is told.
std::vector<Vec3> oneEuro(const std::vector<Vec3>& raw, const std::vector<double>& stepsS,
                          const marq::track::OneEuroConfig& c) {
    std::vector<Vec3> out{raw.front()};
    Vec3 t = raw.front(), speed = Vec3::Zero();
    for (std::size_t i = 1; i < raw.size(); ++i) {
        const double dt = stepsS[i];
        const double aD = i == 1 ? 1.0 : alphaOf(c.derivativeCutoffHz, dt);
        speed += aD * ((raw[i] - t) / dt - speed);
        t += alphaOf(c.minCutoffHz + c.beta * speed.norm(), dt) * (raw[i] - t);
        out.push_back(t);
    }
    return out;
}

std::optional<Vec3> markerT(std::span<const marq::track::Detection> found) {
    for (const auto& d : found) {
        if (d.id == kMarkerId && d.hasPose) return d.markerToCamera.t;
    }
    return std::nullopt;
}

/// Runs the unfiltered and the filtered tracker on the same views.
struct TrackedPoses {
    std::vector<Vec3> raw, filtered;
};

double worstDifferenceMm(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    double worst = 0;
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] - b[i]).norm());
    return worst * 1000;
}

TEST(PoseFilterTimestamps, DroppedFramesStretchTheStep) {
    Sweep sweep;
    auto raw = marq::track::createTracker(sweep.config(false));
    auto smooth = marq::track::createTracker(sweep.config(true));
    const auto times = irregularTimes();
    TrackedPoses run;
    std::vector<std::uint8_t> luma;
    for (std::int64_t ns : times) {
        sweep.render(ns, luma);
        marq::track::LumaView view{luma.data(), 640, 480, 640, 1};
        view.timestampNs = ns;
        const auto r = markerT(raw->detect(view));
        const auto f = markerT(smooth->detect(view));
        ASSERT_TRUE(r && f) << "marker lost at " << ns << " ns";
        run.raw.push_back(*r);
        run.filtered.push_back(*f);
    }
    std::vector<double> realSteps{0}, assumedSteps{0};
    for (std::size_t i = 1; i < times.size(); ++i) {
        realSteps.push_back(static_cast<double>(times[i] - times[i - 1]) * 1e-9);
        assumedSteps.push_back(1.0 / 30);
    }
    const auto config = sweep.config(true).poseFilter;
    const double realError = worstDifferenceMm(run.filtered, oneEuro(run.raw, realSteps, config));
    const double assumedError =
        worstDifferenceMm(run.filtered, oneEuro(run.raw, assumedSteps, config));
    std::printf(
        "dropped frames: filter vs One Euro on the real steps %.2e mm, "
        "on a fixed 1/30 s step %.3f mm\n",
        realError, assumedError);
    EXPECT_LT(realError, 1e-6);
    // A fixed step would misjudge the speed at each gap by 2x and 3x.
    EXPECT_GT(assumedError, 0.2);
}

TEST(PoseFilterTimestamps, ViewsWithoutATimeUseTheFrameRate) {
    Sweep sweep;
    auto raw = marq::track::createTracker(sweep.config(false));
    auto smooth = marq::track::createTracker(sweep.config(true));
    TrackedPoses run;
    std::vector<std::uint8_t> luma;
    for (int slot = 0; slot < 6; ++slot) {
        sweep.render(slot * kFrameNs, luma);
        const marq::track::LumaView view{luma.data(), 640, 480, 640, 1};
        ASSERT_EQ(view.timestampNs, marq::track::LumaView::kNoTimestamp);
        const auto r = markerT(raw->detect(view));
        const auto f = markerT(smooth->detect(view));
        ASSERT_TRUE(r && f);
        run.raw.push_back(*r);
        run.filtered.push_back(*f);
    }
    const std::vector<double> steps(run.raw.size(), 1.0 / 30);
    EXPECT_LT(
        worstDifferenceMm(run.filtered, oneEuro(run.raw, steps, sweep.config(true).poseFilter)),
        1e-6);
}

TEST(PoseFilterTimestamps, ReplayUsesTheRecordedTimes) {
    if (!std::string(MARQ_EMULATOR).empty()) GTEST_SKIP() << "renders 9 frames; slow under qemu";
    Sweep sweep;
    const auto file = marq::testing::scratchDirectory() / "marq_test_filter_times.raw";
    const auto times = irregularTimes();
    {
        marq::capture::StreamInfo info;
        info.width = 640;
        info.height = 480;
        info.format = marq::capture::PixelFormat::Grey;
        info.fpsNumerator = 30;
        info.fpsDenominator = 1;
        marq::capture::RawRecorder recorder(file, info);
        std::vector<std::uint8_t> luma;
        for (std::size_t i = 0; i < times.size(); ++i) {
            sweep.render(times[i], luma);
            marq::capture::Frame frame;
            frame.sequence = i;
            frame.timestampNs = times[i];
            frame.width = 640;
            frame.height = 480;
            frame.format = marq::capture::PixelFormat::Grey;
            frame.planes[0] = {luma.data(), 640, 1, -1, 0};
            frame.planeCount = 1;
            recorder.write(frame);
        }
        recorder.close();
    }
    marq::capture::RawSource source(file);
    auto raw = marq::track::createTracker(sweep.config(false));
    auto smooth = marq::track::createTracker(sweep.config(true));
    TrackedPoses run;
    std::vector<std::int64_t> seen;
    for (marq::capture::FrameRef frame; nextFrame(source, frame);) {
        const marq::track::LumaView view = marq::app::lumaViewOf(*frame);
        seen.push_back(view.timestampNs);
        const auto r = markerT(raw->detect(view));
        const auto f = markerT(smooth->detect(view));
        ASSERT_TRUE(r && f);
        run.raw.push_back(*r);
        run.filtered.push_back(*f);
    }
    std::filesystem::remove(file);
    std::filesystem::remove(file.string() + ".idx");
    EXPECT_EQ(seen, times);
    std::vector<double> steps{0};
    for (std::size_t i = 1; i < times.size(); ++i)
        steps.push_back(static_cast<double>(times[i] - times[i - 1]) * 1e-9);
    EXPECT_LT(
        worstDifferenceMm(run.filtered, oneEuro(run.raw, steps, sweep.config(true).poseFilter)),
        1e-6);
}

}  // namespace
