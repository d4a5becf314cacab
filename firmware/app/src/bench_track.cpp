// `marq bench track`: the project's tracker against libapriltag (tag36h11,
// quad_decimate 1 and 2, one thread, refine_edges on) on the image sets of
// marq::synth::renderBenchPicture, with recall, false positives, corner RMSE
// against the ground truth and time per frame.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "bench_common.h"
#include "commands.h"
#include "marq/app/cli.h"
#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "marq/synth/bench_scenes.h"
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
            break;
        }
    }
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

}  // namespace

int benchTrack(int argc, char** argv) {
    ArgParser args("marq bench track",
                   "Recall, false positives (wrong id, or a corner more than 3 px off), corner\n"
                   "RMSE against the ground truth (px, over the markers found) and ms per frame\n"
                   "(median, p95; each frame the best of --repeats runs) of the marq tracker and\n"
                   "libapriltag (tag36h11, quad_decimate 1.0 and 2.0, 1 thread, refine_edges)\n"
                   "on image sets rendered in memory by marq synth at 640x480 and 1280x720.");
    args.option("frames", "N", "pictures per set and size (default 8)");
    args.option("repeats", "N", "timed runs per picture, the best counts (default 3)");
    args.option("sets", "LIST", "comma-separated sets (default: all)");
    args.option("sizes", "LIST", "comma-separated WxH (default: 640x480,1280x720)");
    if (!args.parse(argc, argv)) return 0;
    const long frames = args.integer("frames", 8);
    const long repeats = args.integer("repeats", 3);
    if (frames < 1 || repeats < 1)
        throw Error("marq bench track: --frames and --repeats must be at least 1");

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
            if (!known) throw Error("marq bench track: unknown set '" + name + "'");
        }
    } else {
        sets = synth::allBenchConditions();
    }
    std::vector<std::pair<int, int>> sizes;
    for (const std::string& s : splitList(args.value("sizes").value_or("640x480,1280x720"))) {
        int w = 0, h = 0;
        if (std::sscanf(s.c_str(), "%dx%d", &w, &h) != 2 || w < 64 || h < 64)
            throw Error("marq bench track: size '" + s + "' is not WxH (at least 64x64)");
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
    std::printf("| set | size | tracker | recall | FP | corner RMSE px | median ms | p95 ms |\n");
    std::printf("|---|---|---|---:|---:|---:|---:|---:|\n");
    for (const auto condition : sets) {
        for (const auto& [width, height] : sizes) {
            std::vector<synth::BenchPicture> pictures;
            for (long i = 0; i < frames; ++i)
                pictures.push_back(
                    synth::renderBenchPicture(condition, width, height, static_cast<int>(i)));
            for (const Contender& contender : contenders) {
                auto tracker = track::createTracker(contender.config);
                Score score;
                for (const auto& picture : pictures) {
                    const track::LumaView view{picture.luma.data(), width, height, width, 1};
                    tracker->detect(view);  // warm-up: buffers sized for this picture
                    double best = 1e30;
                    for (long r = 0; r < repeats; ++r) {
                        const std::int64_t start = monotonicNs();
                        tracker->detect(view);
                        best = std::min(best, static_cast<double>(monotonicNs() - start) * 1e-6);
                    }
                    score.ms.push_back(best);
                    scorePicture(picture, tracker->detect(view), score);
                }
                const double recall =
                    score.expected ? static_cast<double>(score.found) / score.expected : 1.0;
                const double rmse =
                    score.corners ? std::sqrt(score.squaredCornerError / score.corners) : 0.0;
                const double median = percentileOf(score.ms, 0.5);
                const double p95 = percentileOf(score.ms, 0.95);
                std::printf("| %s | %dx%d | %s | %.3f (%d/%d) | %d | %.4f | %.3f | %.3f |\n",
                            std::string(synth::benchConditionName(condition)).c_str(), width,
                            height, contender.label.c_str(), recall, score.found, score.expected,
                            score.falsePositives, rmse, median, p95);
                std::fflush(stdout);
            }
        }
    }
    return 0;
}

}  // namespace marq::app
