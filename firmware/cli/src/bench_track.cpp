// `marq bench track`: the project's tracker against libapriltag (tag36h11,
// quad_decimate 1 and 2, one thread, refine_edges on) on the image sets of
// marq::synth::renderBenchPicture, with recall, false positives, corner RMSE
// against the ground truth and time per frame; then the pose jitter of the
// marq estimator and of libapriltag's (estimate_tag_pose) on a static, noisy
// sequence.

#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
#include <apriltag/tag36h11.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "bench_common.h"
#include "commands.h"
#include "marq/base/clock.h"
#include "marq/base/command_line.h"
#include "marq/base/error.h"
#include "marq/synth/bench_scenes.h"
#include "marq/synth/board.h"
#include "marq/synth/camera_path.h"
#include "marq/track/tracker.h"

namespace marq::app {
namespace {

struct Contender {
    std::string label;
    track::TrackerConfig config;
};

struct Score {
    int expected = 0, found = 0, falsePositives = 0;
    double squaredCornerError = 0;
    int corners = 0;
    std::vector<double> ms;
    /// Per stage (Tracker::stageTimes), per picture: ms of its best run.
    std::vector<std::string_view> stages;
    std::vector<std::vector<double>> stageMs;
    /// Per expected marker, in picture order: the sum of its four squared
    /// corner errors, or -1 when it was not found.
    std::vector<double> markerSquaredError;
};

// A detection counts as right when every corner is within this of the truth.
constexpr double kCornerTolerancePx = 3.0;

void scorePicture(const synth::BenchPicture& picture, std::span<const track::Detection> found,
                  Score& score) {
    for (const track::Detection& d : found) {
        const synth::BenchMarker* truth = nullptr;
        for (const auto& m : picture.markers) {
            if (m.id == d.id) truth = &m;
        }
        double worst = 1e9;
        if (truth != nullptr) {
            worst = 0;
            for (int c = 0; c < 4; ++c)
                worst = std::max(worst, (d.corners[c] - truth->corners[c]).norm());
        }
        if (worst > kCornerTolerancePx) ++score.falsePositives;
    }
    for (const auto& m : picture.markers) {
        if (!m.expected) continue;
        ++score.expected;
        score.markerSquaredError.push_back(-1);
        for (const track::Detection& d : found) {
            if (d.id != m.id) continue;
            double worst = 0, squared = 0;
            for (int c = 0; c < 4; ++c) {
                const double e = (d.corners[c] - m.corners[c]).norm();
                worst = std::max(worst, e);
                squared += e * e;
            }
            if (worst > kCornerTolerancePx) continue;
            ++score.found;
            score.squaredCornerError += squared;
            score.corners += 4;
            score.markerSquaredError.back() = squared;
            break;
        }
    }
}

/// The stage table's header: one column per stage the tracker reports
/// (none: no table).
std::string stageHeaderOf(const Score& score) {
    if (score.stages.empty()) return {};
    std::string names = "| set | size |", rule = "|---|---|";
    for (const std::string_view stage : score.stages) {
        names += " " + std::string(stage) + " |";
        rule += "---:|";
    }
    return names + " sum |\n" + rule + "---:|\n";
}

/// One row of the stage table: the median of each stage over the pictures.
std::string stageRowOf(synth::BenchCondition condition, int width, int height, Score& score) {
    if (score.stageMs.empty()) return {};
    std::string row = "| " + std::string(synth::benchConditionName(condition)) + " | " +
                      std::to_string(width) + "x" + std::to_string(height) + " |";
    std::vector<double> sums(score.stageMs[0].size(), 0.0);
    char cell[32];
    for (std::vector<double>& perPicture : score.stageMs) {
        for (std::size_t i = 0; i < perPicture.size(); ++i) sums[i] += perPicture[i];
        std::snprintf(cell, sizeof cell, " %.3f |", percentileOf(perPicture, 0.5));
        row += cell;
    }
    std::snprintf(cell, sizeof cell, " %.3f |\n", percentileOf(sums, 0.5));
    return row + cell;
}

std::vector<std::string> splitList(const std::string& list) {
    std::vector<std::string> out;
    std::size_t start = 0;
    while (start <= list.size()) {
        const std::size_t comma = std::min(list.find(',', start), list.size());
        if (comma > start) out.push_back(list.substr(start, comma - start));
        start = comma + 1;
    }
    return out;
}

/// Spread of a set of poses: RMS distance of the translations from their
/// mean (mm) and RMS angle of the rotations from their chordal mean (deg).
struct Jitter {
    int poses = 0;
    double translationMm = 0, rotationDeg = 0;
};

Jitter jitterOf(const std::vector<Pose>& poses) {
    Jitter out;
    out.poses = static_cast<int>(poses.size());
    if (poses.size() < 2) return out;
    Vec3 meanT = Vec3::Zero();
    Mat3 sumR = Mat3::Zero();
    for (const Pose& p : poses) {
        meanT += p.t;
        sumR += p.R;
    }
    meanT /= static_cast<double>(poses.size());
    const Eigen::JacobiSVD<Mat3> svd(sumR, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Mat3 meanR = svd.matrixU() * svd.matrixV().transpose();
    if (meanR.determinant() < 0) {
        Mat3 flip = Mat3::Identity();
        flip(2, 2) = -1;
        meanR = svd.matrixU() * flip * svd.matrixV().transpose();
    }
    double squaredT = 0, squaredAngle = 0;
    for (const Pose& p : poses) {
        squaredT += (p.t - meanT).squaredNorm();
        const double c = std::clamp(((meanR.transpose() * p.R).trace() - 1) / 2, -1.0, 1.0);
        squaredAngle += std::pow(std::acos(c), 2);
    }
    out.translationMm = 1000 * std::sqrt(squaredT / static_cast<double>(poses.size()));
    out.rotationDeg =
        std::sqrt(squaredAngle / static_cast<double>(poses.size())) * 180 / std::numbers::pi;
    return out;
}

/// One tag36h11 marker (8 cm) seen from a fixed pose, `frames` renderings
/// that differ only in their sensor noise: every pose difference is jitter.
void benchPoseJitter(int width, int height, int frames, double noiseSigma, double tiltDeg) {
    CameraModel camera;
    camera.width = width;
    camera.height = height;
    camera.fx = camera.fy = 0.9 * width;
    camera.cx = (width - 1) / 2.0;
    camera.cy = (height - 1) / 2.0;
    constexpr double kMarkerM = 0.08;
    const synth::BoardLayout layout = synth::gridBoardLayout(kMarkerM, {42}, 1);
    const synth::BoardTexture texture(layout);
    // The marker about a fifth of the picture wide, tilted about x.
    const double distance = camera.fx * kMarkerM / (0.2 * width);
    const double tilt = tiltDeg * std::numbers::pi / 180;
    const Vec3 target{0.004, -0.003, 0.0};
    const Pose boardToCamera =
        synth::lookAt(target + distance * Vec3{0, -std::sin(tilt), std::cos(tilt)}, target, 0.3);
    synth::Effects effects;
    effects.noiseSigma = noiseSigma;

    track::TrackerConfig marqConfig;
    marqConfig.backend = "marq";
    marqConfig.camera = camera;
    marqConfig.markerSizeM = kMarkerM;
    auto marq = track::createTracker(marqConfig);

    apriltag_family_t* family = tag36h11_create();
    apriltag_detector_t* detector = apriltag_detector_create();
    apriltag_detector_add_family(detector, family);
    detector->quad_decimate = 1.0f;
    detector->nthreads = 1;
    detector->refine_edges = true;

    std::vector<Pose> marqPoses, apriltagPoses;
    std::vector<float> scratch;
    std::vector<std::uint8_t> luma;
    for (int i = 0; i < frames; ++i) {
        synth::renderBoardView(texture, camera, boardToCamera, 4, effects,
                               1000 + static_cast<std::uint64_t>(i), scratch, luma);
        for (const track::Detection& d : marq->detect({luma.data(), width, height, width, 1})) {
            if (d.id == 42 && d.hasPose) marqPoses.push_back(d.markerToCamera);
        }
        image_u8_t image{width, height, width, luma.data()};
        zarray_t* found = apriltag_detector_detect(detector, &image);
        for (int k = 0; k < zarray_size(found); ++k) {
            apriltag_detection_t* det = nullptr;
            zarray_get(found, k, &det);
            if (det->id != 42) continue;
            apriltag_detection_info_t info{det,       kMarkerM,        camera.fx,
                                           camera.fy, camera.cx + 0.5, camera.cy + 0.5};
            apriltag_pose_t pose{};
            estimate_tag_pose(&info, &pose);
            Pose p;
            for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 3; ++c) p.R(r, c) = MATD_EL(pose.R, r, c);
                p.t(r) = MATD_EL(pose.t, r, 0);
            }
            // One calloc each (flexible array member); libapriltag does not
            // export matd_destroy.
            std::free(pose.R);
            std::free(pose.t);
            apriltagPoses.push_back(p);
        }
        apriltag_detections_destroy(found);
    }
    apriltag_detector_destroy(detector);
    tag36h11_destroy(family);

    const double distanceMm = 1000 * boardToCamera.t.norm();
    for (const auto& [label, poses] :
         {std::pair<const char*, const std::vector<Pose>*>{"marq (fixed point)", &marqPoses},
          {"libapriltag estimate_tag_pose", &apriltagPoses}}) {
        const Jitter j = jitterOf(*poses);
        std::printf("| %dx%d | %.0f | %.0f | %.0f | %s | %d/%d | %.3f | %.4f |\n", width, height,
                    distanceMm, tiltDeg, noiseSigma, label, j.poses, frames, j.translationMm,
                    j.rotationDeg);
    }
}

/// Region-of-interest tracking on a moving-camera sequence (marq synth's
/// orbit over the default board, optionally on the cluttered table): the
/// marq tracker with a full pass every frame and with windows around the
/// last frame's markers (a full pass every `interval` frames), and
/// libapriltag. Each frame's time is the best of `repeats` runs of the whole
/// sequence (every run replays the same history); "same as full pass" counts
/// the frames whose detections (ids, every corner within 0.01 px) equal
/// the full-pass tracker's.
void benchSequence(int width, int height, int frames, int repeats, int interval, bool clutter) {
    CameraModel camera;
    camera.width = width;
    camera.height = height;
    camera.fx = camera.fy = 0.9 * width;
    camera.cx = (width - 1) / 2.0;
    camera.cy = (height - 1) / 2.0;
    synth::BoardLayout layout = synth::defaultBoardLayout(0.08);
    layout.clutteredTable = clutter;
    const synth::BoardTexture texture(layout);
    synth::Effects effects;
    effects.noiseSigma = 2;
    std::vector<std::vector<std::uint8_t>> pictures(static_cast<std::size_t>(frames));
    std::vector<float> scratch;
    for (int f = 0; f < frames; ++f) {
        // A quarter of the orbit: the camera sweeps, markers move 5-20 px a frame.
        const Pose boardToCamera = synth::orbitPose(0.25 * f / frames);
        synth::renderBoardView(texture, camera, boardToCamera, 2, effects,
                               500 + static_cast<std::uint64_t>(f), scratch,
                               pictures[static_cast<std::size_t>(f)]);
    }
    struct Run {
        std::string label;
        track::TrackerConfig config;
        std::vector<double> ms;
        std::vector<std::vector<track::Detection>> found;
        int fullPasses = 0;
    };
    std::vector<Run> runs(3);
    runs[0].label = "marq, full pass every frame";
    runs[1].label = "marq, windows, full pass every " + std::to_string(interval);
    runs[1].config.fullFrameInterval = interval;
    runs[2].label = "apriltag d1";
    runs[2].config.backend = "apriltag";
    for (Run& run : runs) {
        run.ms.assign(static_cast<std::size_t>(frames), 1e30);
        run.found.resize(static_cast<std::size_t>(frames));
        for (int r = 0; r < repeats; ++r) {
            // A fresh tracker per run: every run replays the same history.
            auto tracker = track::createTracker(run.config);
            for (int f = 0; f < frames; ++f) {
                const auto& picture = pictures[static_cast<std::size_t>(f)];
                const std::int64_t start = monotonicNs();
                const auto found = tracker->detect({picture.data(), width, height, width, 1});
                const double ms = static_cast<double>(monotonicNs() - start) * 1e-6;
                auto& best = run.ms[static_cast<std::size_t>(f)];
                best = std::min(best, ms);
                if (r == 0)
                    run.found[static_cast<std::size_t>(f)].assign(found.begin(), found.end());
            }
        }
    }
    auto sameAs = [](const std::vector<track::Detection>& a,
                     const std::vector<track::Detection>& b) {
        if (a.size() != b.size()) return false;
        for (std::size_t i = 0; i < a.size(); ++i) {
            if (a[i].id != b[i].id || a[i].family != b[i].family) return false;
            for (int c = 0; c < 4; ++c)
                if ((a[i].corners[c] - b[i].corners[c]).norm() > 0.01) return false;
        }
        return true;
    };
    const double fullMedian = percentileOf(runs[0].ms, 0.5);
    for (Run& run : runs) {
        int detections = 0, same = 0;
        for (int f = 0; f < frames; ++f) {
            detections += static_cast<int>(run.found[static_cast<std::size_t>(f)].size());
            same += sameAs(run.found[static_cast<std::size_t>(f)],
                           runs[0].found[static_cast<std::size_t>(f)])
                        ? 1
                        : 0;
        }
        const double median = percentileOf(run.ms, 0.5);
        std::printf("| %s | %dx%d | %s | %d | %d/%d | %.3f | %.3f | %.2f |\n",
                    clutter ? "orbit, cluttered table" : "orbit", width, height, run.label.c_str(),
                    detections, same, frames, median, percentileOf(run.ms, 0.95),
                    fullMedian / median);
    }
}

}  // namespace

int benchTrack(int argc, char** argv) {
    ArgParser args("marq bench track",
                   "Recall, false positives (wrong id, or a corner more than 3 px off), corner\n"
                   "RMSE against the ground truth (px, over the markers found) and ms per frame\n"
                   "(median, p95; each frame the best of --repeats runs) of the marq tracker and\n"
                   "libapriltag (tag36h11, quad_decimate 1.0 and 2.0, 1 thread, refine_edges)\n"
                   "on image sets rendered in memory by marq synth at 640x480 and 1280x720.");
    args.integerOption("frames", "N", "pictures per set and size (default 8)");
    args.integerOption("repeats", "N", "timed runs per picture, the best counts (default 3)");
    args.option("sets", "LIST", "comma-separated sets (default: all)");
    args.option("sizes", "LIST", "comma-separated WxH (default: 640x480,1280x720)");
    args.integerOption("sequence-frames", "N",
                       "frames of the region-of-interest sequences (default 48; 0 skips them)");
    args.integerOption("full-frame-interval", "N",
                       "full pass every N frames in the region-of-interest run (default 8)");
    args.integerOption("jitter-frames", "N",
                       "frames of the static pose-jitter sequence (default 60; 0 skips it)");
    if (!args.parse(argc, argv)) return kExitOk;
    const long frames = args.integer("frames", 8);
    const long repeats = args.integer("repeats", 3);
    const long jitterFrames = args.integer("jitter-frames", 60);
    const long sequenceFrames = args.integer("sequence-frames", 48);
    const long interval = args.integer("full-frame-interval", 8);
    if (sequenceFrames < 0 || interval < 1 || interval > 1000)
        throw args.usageError(
            "marq bench track: --sequence-frames must be 0 or more, "
            "--full-frame-interval 1..1000");
    if (frames < 1 || repeats < 1)
        throw args.usageError("marq bench track: --frames and --repeats must be at least 1");
    if (jitterFrames < 0)
        throw args.usageError("marq bench track: --jitter-frames must be 0 or more");

    std::vector<synth::BenchCondition> sets;
    if (const auto list = args.value("sets")) {
        for (const std::string& name : splitList(*list)) {
            bool known = false;
            for (auto c : synth::allBenchConditions()) {
                if (synth::benchConditionName(c) == name) {
                    sets.push_back(c);
                    known = true;
                }
            }
            if (!known) throw args.usageError("marq bench track: unknown set '" + name + "'");
        }
    } else {
        sets = synth::allBenchConditions();
    }
    std::vector<std::pair<int, int>> sizes;
    for (const std::string& s : splitList(args.value("sizes").value_or("640x480,1280x720"))) {
        int w = 0, h = 0;
        if (std::sscanf(s.c_str(), "%dx%d", &w, &h) != 2 || w < 64 || h < 64)
            throw args.usageError("marq bench track: size '" + s + "' is not WxH (at least 64x64)");
        sizes.emplace_back(w, h);
    }

    std::vector<Contender> contenders(3);
    contenders[0].label = "marq";
    contenders[0].config.backend = "marq";
    contenders[1].label = "apriltag d1";
    contenders[1].config.backend = "apriltag";
    contenders[2].label = "apriltag d2";
    contenders[2].config.backend = "apriltag";
    contenders[2].config.decimate = 2.0f;

    std::fputs(benchHeader("track", argc, argv).c_str(), stdout);
    std::printf("# %ld pictures per set and size, best of %ld runs per picture\n", frames, repeats);
    std::printf(
        "# corner RMSE: over the markers the tracker finds; 'on common': over those that\n"
        "# marq and apriltag d1 both find (and this tracker too), with their number\n");
    std::printf(
        "| set | size | tracker | recall | FP | corner RMSE px | RMSE on common px | median ms "
        "| p95 ms |\n");
    std::printf("|---|---|---|---:|---:|---:|---:|---:|---:|\n");
    std::string stageHeader, stageRows;
    for (const auto condition : sets) {
        for (const auto& [width, height] : sizes) {
            std::vector<synth::BenchPicture> pictures;
            for (long i = 0; i < frames; ++i)
                pictures.push_back(
                    synth::renderBenchPicture(condition, width, height, static_cast<int>(i)));
            std::vector<Score> scores(contenders.size());
            for (std::size_t c = 0; c < contenders.size(); ++c) {
                auto tracker = track::createTracker(contenders[c].config);
                Score& score = scores[c];
                for (const auto& picture : pictures) {
                    const track::LumaView view{picture.luma.data(), width, height, width, 1};
                    tracker->detect(view);  // warm-up: buffers sized for this picture
                    double best = 1e30;
                    std::vector<double> bestStages;
                    for (long r = 0; r < repeats; ++r) {
                        const std::int64_t start = monotonicNs();
                        tracker->detect(view);
                        const double ms = static_cast<double>(monotonicNs() - start) * 1e-6;
                        if (ms >= best) continue;
                        best = ms;
                        bestStages.clear();
                        score.stages.clear();
                        for (const track::StageTime& stage : tracker->stageTimes()) {
                            bestStages.push_back(static_cast<double>(stage.ns) * 1e-6);
                            score.stages.push_back(stage.stage);
                        }
                    }
                    score.ms.push_back(best);
                    score.stageMs.resize(bestStages.size());
                    for (std::size_t k = 0; k < bestStages.size(); ++k)
                        score.stageMs[k].push_back(bestStages[k]);
                    scorePicture(picture, tracker->detect(view), score);
                }
            }
            // The issue compares corner accuracy with libapriltag's at
            // quad_decimate 1; a tracker that finds more markers finds more
            // of the hardest ones, so the RMSE over the markers both find
            // tells a worse fit apart from a harder sample.
            const std::vector<double>& marqErrors = scores[0].markerSquaredError;
            const std::vector<double>& apriltagErrors = scores[1].markerSquaredError;
            for (std::size_t c = 0; c < contenders.size(); ++c) {
                Score& score = scores[c];
                double commonSquared = 0;
                int common = 0;
                for (std::size_t m = 0; m < score.markerSquaredError.size(); ++m) {
                    if (marqErrors[m] < 0 || apriltagErrors[m] < 0 ||
                        score.markerSquaredError[m] < 0)
                        continue;
                    commonSquared += score.markerSquaredError[m];
                    ++common;
                }
                const double commonRmse = common ? std::sqrt(commonSquared / (4.0 * common)) : 0.0;
                const double recall =
                    score.expected ? static_cast<double>(score.found) / score.expected : 1.0;
                const double rmse =
                    score.corners ? std::sqrt(score.squaredCornerError / score.corners) : 0.0;
                const double median = percentileOf(score.ms, 0.5);
                const double p95 = percentileOf(score.ms, 0.95);
                std::printf(
                    "| %s | %dx%d | %s | %.3f (%d/%d) | %d | %.4f | %.4f (%d) | %.3f | %.3f |\n",
                    std::string(synth::benchConditionName(condition)).c_str(), width, height,
                    contenders[c].label.c_str(), recall, score.found, score.expected,
                    score.falsePositives, rmse, commonRmse, common, median, p95);
                std::fflush(stdout);
            }
            if (stageHeader.empty()) stageHeader = stageHeaderOf(scores[0]);
            stageRows += stageRowOf(condition, width, height, scores[0]);
        }
    }
    if (!stageRows.empty()) {
        std::printf(
            "\n# marq's stages (docs/tracker.md, 'Stage timings'): median ms per picture, each\n"
            "# picture's best run; 'sum' is the median of the stages' sum\n%s%s",
            stageHeader.c_str(), stageRows.c_str());
    }
    if (sequenceFrames > 0) {
        std::printf(
            "\n# region-of-interest tracking: %ld frames of a camera orbiting the default "
            "board,\n# best of %ld runs per frame; 'same' = frames whose detections equal the "
            "full pass's\n",
            sequenceFrames, repeats);
        std::printf(
            "| sequence | size | tracker | detections | same as full pass | median ms | p95 ms "
            "| speed-up |\n|---|---|---|---:|---:|---:|---:|---:|\n");
        for (const bool clutter : {false, true}) {
            for (const auto& [width, height] : sizes)
                benchSequence(width, height, static_cast<int>(sequenceFrames),
                              static_cast<int>(repeats), static_cast<int>(interval), clutter);
        }
    }
    if (jitterFrames > 0) {
        std::printf(
            "\n# pose jitter: one 8 cm tag36h11 marker, static camera, %ld frames differing "
            "only in sensor noise;\n# RMS spread of translation (mm) and rotation (deg) "
            "about their means\n",
            jitterFrames);
        std::printf(
            "| size | distance mm | tilt deg | noise sigma | estimator | poses | translation mm "
            "| rotation deg |\n|---|---:|---:|---:|---|---:|---:|---:|\n");
        for (const auto& [width, height] : sizes) {
            for (const double tilt : {0.0, 40.0})
                benchPoseJitter(width, height, static_cast<int>(jitterFrames), 3.0, tilt);
        }
    }
    return 0;
}

}  // namespace marq::app
