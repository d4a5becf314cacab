#include "marq/synth/bench_scenes.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "marq/synth/board.h"
#include "marq/synth/camera_path.h"

namespace marq::synth {
namespace {

constexpr int kTag36h11Codes = 587;

std::vector<int> distinctIds(std::mt19937_64& rng, int count) {
    std::vector<int> ids;
    std::uniform_int_distribution<int> pick(0, kTag36h11Codes - 1);
    while (static_cast<int>(ids.size()) < count) {
        const int id = pick(rng);
        if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
    }
    return ids;
}

}  // namespace

std::string_view benchConditionName(BenchCondition condition) {
    switch (condition) {
        case BenchCondition::Clean: return "clean";
        case BenchCondition::MotionBlur: return "motion-blur";
        case BenchCondition::Noise: return "noise";
        case BenchCondition::LowLight: return "low-light";
        case BenchCondition::GradientVignetting: return "gradient-vignetting";
        case BenchCondition::Occlusion: return "occlusion";
        case BenchCondition::Tiny: return "tiny";
        case BenchCondition::SteepTilt: return "steep-tilt";
        case BenchCondition::ManyMarkers: return "many-markers";
        case BenchCondition::Clutter: return "clutter";
    }
    return "unknown";
}

const std::vector<BenchCondition>& allBenchConditions() {
    static const std::vector<BenchCondition> all = {
        BenchCondition::Clean,    BenchCondition::MotionBlur,         BenchCondition::Noise,
        BenchCondition::LowLight, BenchCondition::GradientVignetting, BenchCondition::Occlusion,
        BenchCondition::Tiny,     BenchCondition::SteepTilt,          BenchCondition::ManyMarkers,
        BenchCondition::Clutter};
    return all;
}

BenchPicture renderBenchPicture(BenchCondition condition, int width, int height, int index) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(condition) * 7919ULL +
                        static_cast<std::uint64_t>(index) * 104729ULL +
                        static_cast<std::uint64_t>(width));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    constexpr double kPi = std::numbers::pi;

    BenchPicture picture;
    picture.width = width;
    picture.height = height;
    picture.markerSizeM = 0.08;
    CameraModel& camera = picture.camera;
    camera.width = width;
    camera.height = height;
    camera.fx = camera.fy = 0.9 * width;
    camera.cx = (width - 1) / 2.0;
    camera.cy = (height - 1) / 2.0;

    int count = 4;
    if (condition == BenchCondition::ManyMarkers) count = 1 + static_cast<int>(unit(rng) * 12);
    if (condition == BenchCondition::Tiny) count = 12;
    const int columns =
        std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count)))));
    BoardLayout layout = gridBoardLayout(picture.markerSizeM, distinctIds(rng, count), columns);
    layout.clutteredTable = condition == BenchCondition::Clutter;
    const BoardTexture texture(layout);

    // Distance: the board spans 45-75 % of the picture width; tiny markers
    // are 12-20 px across instead.
    const double boardWidth = std::max(layout.paperWidthM, layout.paperHeightM);
    double distance = camera.fx * boardWidth / ((0.45 + 0.3 * unit(rng)) * std::min(width, height));
    if (condition == BenchCondition::Tiny)
        distance = camera.fx * picture.markerSizeM / (12 + 8 * unit(rng));
    double tilt = 40.0 * unit(rng) * kPi / 180;
    if (condition == BenchCondition::SteepTilt) tilt = (55 + 15 * unit(rng)) * kPi / 180;
    const double azimuth = 2 * kPi * unit(rng);
    const double roll = 2 * kPi * unit(rng);
    const Vec3 target{0.02 * (unit(rng) - 0.5), 0.02 * (unit(rng) - 0.5), 0.0};
    const Vec3 direction{std::sin(tilt) * std::sin(azimuth), -std::sin(tilt) * std::cos(azimuth),
                         std::cos(tilt)};
    const Pose boardToCamera = lookAt(target + distance * direction, target, roll);

    Effects effects;
    switch (condition) {
        case BenchCondition::MotionBlur:
            effects.motionBlurPx = 10 + 10 * unit(rng);
            effects.motionBlurAngleRad = kPi * unit(rng);
            break;
        case BenchCondition::Noise: effects.noiseSigma = 6; break;
        case BenchCondition::LowLight:
            effects.lightGain = 0.12 + 0.08 * unit(rng);
            effects.noiseSigma = 1.5;
            break;
        case BenchCondition::GradientVignetting:
            effects.gradient = 0.6;
            effects.gradientAngleRad = 2 * kPi * unit(rng);
            effects.vignetting = 0.5;
            break;
        default: break;
    }
    std::vector<float> scratch;
    renderBoardView(texture, camera, boardToCamera, 4, effects, rng(), scratch, picture.luma);

    const double outerHalf = texture.markerOuterSizeM() / 2;
    for (const BoardMarker& marker : layout.markers) {
        const Pose markerToCamera = boardToCamera * Pose{Mat3::Identity(), marker.centre};
        BenchMarker truth;
        truth.id = marker.id;
        bool inFront = true;
        const auto object = markerCornersInMarkerFrame(picture.markerSizeM);
        for (int c = 0; c < 4; ++c) {
            const auto p = camera.project(markerToCamera.apply(object[c]));
            inFront = inFront && p.has_value();
            if (p) truth.corners[c] = *p;
        }
        if (!inFront) continue;
        truth.expected = markerToCamera.R.col(2).dot(-markerToCamera.t) > 0;
        for (double sx : {-outerHalf, outerHalf}) {
            for (double sy : {-outerHalf, outerHalf}) {
                const auto p = camera.project(markerToCamera.apply(Vec3{sx, sy, 0}));
                truth.expected = truth.expected && p && p->x() >= 1 && p->y() >= 1 &&
                                 p->x() <= width - 2 && p->y() <= height - 2;
            }
        }
        picture.markers.push_back(truth);
    }

    if (condition == BenchCondition::Occlusion && !picture.markers.empty()) {
        // A fingertip over the middle of one side: it cuts the border and
        // covers some of the data cells next to it.
        BenchMarker& victim = picture.markers.front();
        const int side = static_cast<int>(unit(rng) * 4) & 3;
        const Vec2 a = victim.corners[side], b = victim.corners[(side + 1) & 3];
        Vec2 centre{0, 0};
        for (const Vec2& c : victim.corners) centre += c / 4;
        const Vec2 mid = (a + b) / 2;
        const double edge = (b - a).norm();
        const Vec2 disc = mid + (centre - mid).normalized() * (0.08 * edge);
        const double radius = 0.22 * edge;
        const auto grey = static_cast<std::uint8_t>(150 + 40 * unit(rng));
        for (int y = std::max(0, static_cast<int>(disc.y() - radius));
             y <= std::min(height - 1, static_cast<int>(disc.y() + radius)); ++y) {
            for (int x = std::max(0, static_cast<int>(disc.x() - radius));
                 x <= std::min(width - 1, static_cast<int>(disc.x() + radius)); ++x) {
                if ((Vec2(x, y) - disc).norm() <= radius)
                    picture.luma[static_cast<std::size_t>(y) * width + x] = grey;
            }
        }
        victim.occluded = true;
    }
    return picture;
}

}  // namespace marq::synth
