// `marq bench pose`: what the pose stage's options cost and give: corner
// undistortion by table vs iteration, the undistortion table's build vs cache
// load, single-marker and board poses (fixed point vs double), the One Euro
// filter and its jitter reduction, and RGB to luminance conversion.

#include <Eigen/Geometry>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <vector>

#include "bench_common.h"
#include "commands.h"
#include "marq/base/command_line.h"
#include "marq/synth/board.h"
#include "marq/synth/camera_path.h"
#include "marq/track/board.h"
#include "marq/track/luma_convert.h"
#include "marq/track/pose_filter.h"
#include "marq/track/tracker.h"
#include "marq/track/undistortion_map.h"

namespace marq::app {
namespace {

using Clock = std::chrono::steady_clock;

double microsecondsSince(Clock::time_point start) {
    return std::chrono::duration<double, std::micro>(Clock::now() - start).count();
}

/// Median and p95 of `repeats` runs of `body` (microseconds per call of body / perCall).
template <typename Body>
void row(const char* what, int repeats, double perCall, Body&& body) {
    std::vector<double> samples;
    samples.reserve(static_cast<std::size_t>(repeats));
    for (int i = 0; i < repeats; ++i) {
        const auto start = Clock::now();
        body();
        samples.push_back(microsecondsSince(start) / perCall);
    }
    const double p50 = percentileOf(samples, 0.5), p95 = percentileOf(samples, 0.95);
    std::printf("| %-52s | %10.3f | %10.3f |\n", what, p50, p95);
}

CameraModel wideLens() {
    // ARToolKitPlus's PGR 2.5 mm lens (k1 -0.42) at 640x480.
    CameraModel c;
    c.width = 640;
    c.height = 480;
    c.cx = 259.3788;
    c.cy = 213.4621;
    c.fx = 492.3701;
    c.fy = 493.2591;
    c.distortion = {-0.41862, 0.17914, -0.00024758, 0.0025837, 0, 0, 0, 0};
    return c;
}

volatile double sink = 0;

}  // namespace

int benchPose(int argc, char** argv) {
    ArgParser args("marq bench pose",
                   "Times the pose stage's parts (us per call, p50 and p95 over the repeats)\n"
                   "and measures the One Euro filter's jitter reduction on a static view.");
    args.integerOption("repeats", "N", "repeats per row (default 200)");
    if (!args.parse(argc, argv)) return kExitOk;
    const int repeats = static_cast<int>(args.integer("repeats", 200));
    std::fputs(benchHeader("pose", argc, argv).c_str(), stdout);

    const CameraModel camera = wideLens();
    std::printf("| %-52s | %10s | %10s |\n", "what (640x480, k1 -0.42 lens)", "p50 us", "p95 us");
    std::printf("|%s|%s|%s|\n", std::string(54, '-').c_str(), std::string(12, '-').c_str(),
                std::string(12, '-').c_str());

    // Undistortion of corners: 1000 positions spread over the picture.
    std::vector<Vec2> corners;
    corners.reserve(1000);
    for (int i = 0; i < 1000; ++i)
        corners.emplace_back((i * 37) % 640 + 0.37, (i * 53) % 480 + 0.61);
    row("corner undistortion, iterative (CameraModel)", repeats, 1000, [&] {
        for (const Vec2& c : corners) sink = sink + camera.pixelToNormalized(c).x();
    });
    const auto cacheDir = std::filesystem::temp_directory_path() / "marq-bench-pose";
    std::filesystem::remove_all(cacheDir);
    const auto buildStart = Clock::now();
    const track::UndistortionMap built = track::UndistortionMap::build(camera);
    const double buildUs = microsecondsSince(buildStart);
    track::UndistortionMap::cached(camera, cacheDir);  // writes the file
    row("corner undistortion, table (Q8 -> Q16 lookup)", repeats, 1000, [&] {
        std::int64_t x = 0, y = 0;
        for (const Vec2& c : corners) {
            built.idealQ16(static_cast<std::int32_t>(c.x() * 256),
                           static_cast<std::int32_t>(c.y() * 256), x, y);
            sink = sink + static_cast<double>(x);
        }
    });
    row("undistortion table: load from the cache file", std::max(5, repeats / 20), 1, [&] {
        sink = sink + track::UndistortionMap::cached(camera, cacheDir).ideal({1, 1}).x();
    });
    std::printf("| %-52s | %10.0f | %10s |\n", "undistortion table: build (once per calibration)",
                buildUs, "-");
    std::filesystem::remove_all(cacheDir);

    // A rendered 4 x 3 board for the pose rows.
    std::vector<int> ids;
    ids.reserve(12);
    for (int i = 0; i < 12; ++i) ids.push_back(3 * i + 1);
    const synth::BoardLayout layout = synth::gridBoardLayout(0.04, ids, 4);
    const synth::BoardTexture texture(layout);
    const CameraModel pinhole{640, 480, 600, 600, 319.5, 239.5, {}};
    std::vector<float> scratch;
    std::vector<std::uint8_t> luma;
    synth::Effects effects;
    effects.noiseSigma = 3;
    const Pose view = synth::lookAt(Vec3(0.12, -0.15, 0.40), Vec3(0, 0, 0), 0.2);
    synth::renderBoardView(texture, pinhole, view, 2, effects, 1, scratch, luma);
    track::TrackerConfig config;
    config.camera = pinhole;
    config.markerSizeM = layout.markerSizeM;
    auto detector = track::createTracker(config);
    std::vector<track::Detection> found;
    for (const auto& d : detector->detect({luma.data(), 640, 480, 640, 1})) found.push_back(d);
    for (track::PoseArithmetic arithmetic :
         {track::PoseArithmetic::FixedPoint, track::PoseArithmetic::Double}) {
        const bool isFixed = arithmetic == track::PoseArithmetic::FixedPoint;
        row(isFixed ? "single-marker pose, fixed point" : "single-marker pose, double", repeats,
            static_cast<double>(found.size()), [&] {
                for (const auto& d : found)
                    sink = sink + track::estimateSquarePose(d.corners, 0.04, pinhole, arithmetic)
                                      .markerToCamera.t.z();
            });
    }
    track::Board board;
    board.family = track::MarkerFamily::Tag36h11;
    for (const auto& m : layout.markers) {
        track::BoardMarker marker{m.id, {}};
        const auto c = markerCornersInMarkerFrame(layout.markerSizeM);
        for (int k = 0; k < 4; ++k) marker.corners[k] = m.centre + c[k];
        board.markers.push_back(marker);
    }
    track::BoardEstimator estimator(board);
    char label[96];
    for (track::PoseArithmetic arithmetic :
         {track::PoseArithmetic::FixedPoint, track::PoseArithmetic::Double}) {
        std::snprintf(label, sizeof label, "board pose, %zu markers, %s", found.size(),
                      arithmetic == track::PoseArithmetic::FixedPoint ? "fixed point" : "double");
        row(label, repeats, 1, [&] {
            sink = sink + estimator.estimate(found, pinhole, arithmetic).boardToCamera.t.z();
        });
    }
    track::OneEuroConfig euro;
    euro.enabled = true;
    track::PoseFilter filter(euro);
    std::int64_t time = 0;
    std::snprintf(label, sizeof label, "One Euro filter, per pose (%zu markers a frame)",
                  found.size());
    row(label, repeats, static_cast<double>(found.size()),
        [&] { filter.apply(found, {}, time += 33'333'333); });

    // RGB to luminance on the rendered frame.
    std::vector<std::uint8_t> rgb24, rgb565;
    for (std::uint8_t v : luma) {
        rgb24.insert(rgb24.end(), {v, v, v});
        const int word = ((v >> 3) << 11) | ((v >> 2) << 5) | (v >> 3);
        rgb565.push_back(static_cast<std::uint8_t>(word & 0xff));
        rgb565.push_back(static_cast<std::uint8_t>(word >> 8));
    }
    track::LumaConverter converter;
    row("RGB24 -> luminance, 640x480 frame", repeats, 1, [&] {
        sink =
            sink +
            converter.convert({rgb24.data(), 640, 480, 640 * 3, track::PackedRgb::Rgb24}).at(1, 1);
    });
    row("RGB565 -> luminance, 640x480 frame", repeats, 1, [&] {
        sink =
            sink + converter.convert({rgb565.data(), 640, 480, 640 * 2, track::PackedRgb::Rgb565})
                       .at(1, 1);
    });

    // Jitter on a static view: frames differ only in sensor noise.
    std::printf(
        "\n| static view, 60 frames, sigma 6 noise | marker t jitter mm | rotation deg | board t "
        "mm |\n");
    std::printf("|---|---|---|---|\n");
    effects.noiseSigma = 6;
    for (bool filtered : {false, true}) {
        track::TrackerConfig c;
        c.camera = pinhole;
        c.markerSizeM = layout.markerSizeM;
        c.boards = {board};
        c.poseFilter.enabled = filtered;
        auto tracker = track::createTracker(c);
        std::map<int, std::vector<Pose>> poses;
        std::vector<Vec3> boardT;
        for (int f = 0; f < 60; ++f) {
            synth::renderBoardView(texture, pinhole, view, 1, effects, 100 + f, scratch, luma);
            const auto out = tracker->detect({luma.data(), 640, 480, 640, 1});
            if (f < 15) continue;  // the filter settles
            for (const auto& d : out) poses[d.id].push_back(d.markerToCamera);
            if (tracker->boardPoses()[0].valid)
                boardT.push_back(tracker->boardPoses()[0].boardToCamera.t);
        }
        double t2 = 0, r2 = 0, b2 = 0;
        int n = 0;
        for (const auto& [id, list] : poses) {
            Vec3 mean = Vec3::Zero();
            for (const Pose& p : list) mean += p.t;
            mean /= static_cast<double>(list.size());
            for (const Pose& p : list) {
                t2 += (p.t - mean).squaredNorm();
                r2 += std::pow(Eigen::AngleAxisd(p.R.transpose() * list.front().R).angle() * 180 /
                                   std::numbers::pi,
                               2);
                ++n;
            }
        }
        Vec3 mean = Vec3::Zero();
        for (const Vec3& t : boardT) mean += t;
        mean /= static_cast<double>(std::max<std::size_t>(1, boardT.size()));
        for (const Vec3& t : boardT) b2 += (t - mean).squaredNorm();
        std::printf(
            "| %s | %.4f | %.4f | %.4f |\n", filtered ? "One Euro (defaults)" : "unfiltered",
            std::sqrt(t2 / std::max(1, n)) * 1000, std::sqrt(r2 / std::max(1, n)),
            std::sqrt(b2 / static_cast<double>(std::max<std::size_t>(1, boardT.size()))) * 1000);
    }
    return 0;
}

}  // namespace marq::app
