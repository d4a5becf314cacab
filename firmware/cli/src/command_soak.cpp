// marq soak: the device pipeline on a looping recording for a fixed time,
// watching what a kiosk that runs for months cannot afford to grow: its
// resident memory and its open descriptors, with the stages' p99 beside
// them. The frame loop is marqd's (app::runLoop over app::buildPipeline),
// compositing in software.

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "commands.h"
#include "marq/app/frame_loop.h"
#include "marq/app/pipeline.h"
#include "marq/app/run.h"
#include "marq/base/clock.h"
#include "marq/base/command_line.h"
#include "marq/base/error.h"
#include "marq/base/event_loop.h"
#include "marq/base/log.h"
#include "marq/synth/demo_video.h"
#include "marq/synth/recorder.h"

namespace marq::app {
namespace {

/// Resident set size in KiB (/proc/self/statm, second field, in pages).
long residentKb() {
    std::ifstream statm("/proc/self/statm");
    long size = 0, resident = 0;
    if (!(statm >> size >> resident)) throw Error("cannot read /proc/self/statm");
    return resident * (::sysconf(_SC_PAGESIZE) / 1024);
}

/// Open descriptors, not counting the one that lists them.
long openFds() {
    long count = 0;
    for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator("/proc/self/fd"))
        ++count;
    return count - 1;
}

/// The stages a soak reports: capture, track and the compositor's three.
struct SoakStage {
    Stage stage;
    const char* column;
};
constexpr SoakStage kSoakStages[] = {{Stage::Video, "capture_p99"},
                                     {Stage::Tracking, "track_p99"},
                                     {Stage::Render, "render_p99"},
                                     {Stage::Overlay, "overlay_p99"},
                                     {Stage::Present, "present_p99"}};

struct Sample {
    double seconds = 0;
    std::uint64_t frames = 0;
    long rssKb = 0;
    long fds = 0;
};

class SoakReport {
public:
    SoakReport(std::int64_t startNs, const RunStats& stats) : startNs_(startNs), stats_(stats) {
        std::printf("%8s %8s %7s %9s %4s", "t_s", "frames", "fps", "rss_kb", "fds");
        for (const SoakStage& s : kSoakStages) std::printf(" %11s", s.column);
        std::printf("\n");
        std::fflush(stdout);
    }

    /// One row: the interval since the last one.
    void row(std::int64_t nowNs) {
        Sample s{static_cast<double>(nowNs - startNs_) * 1e-9, stats_.frames(), residentKb(),
                 openFds()};
        const double interval = s.seconds - (samples_.empty() ? 0.0 : samples_.back().seconds);
        const std::uint64_t framesBefore = samples_.empty() ? 0 : samples_.back().frames;
        const double fps =
            interval > 0 ? static_cast<double>(s.frames - framesBefore) / interval : 0.0;
        std::printf("%8.1f %8llu %7.1f %9ld %4ld", s.seconds,
                    static_cast<unsigned long long>(s.frames), fps, s.rssKb, s.fds);
        for (std::size_t i = 0; i < std::size(kSoakStages); ++i) {
            const Stage stage = kSoakStages[i].stage;
            const Percentiles p = stats_.stagePercentilesSince(stage, since_[i]);
            since_[i] = stats_.stageSamples(stage);
            if (p.present) {
                std::printf(" %11.3f", p.p99Ms);
            } else {
                std::printf(" %11s", "-");
            }
        }
        std::printf("\n");
        std::fflush(stdout);
        samples_.push_back(s);
    }

    const std::vector<Sample>& samples() const { return samples_; }

private:
    std::int64_t startNs_;
    const RunStats& stats_;
    std::array<std::uint64_t, std::size(kSoakStages)> since_{};
    std::vector<Sample> samples_;
};

/// The verdict over the samples after the warm-up: true when RSS grew by at
/// most `toleranceKb` over its first value there and no descriptor opened or
/// closed.
bool verdict(const std::vector<Sample>& samples, double warmUpSeconds, long toleranceKb) {
    const auto first = std::find_if(samples.begin(), samples.end(),
                                    [&](const Sample& s) { return s.seconds >= warmUpSeconds; });
    if (first == samples.end() || std::next(first) == samples.end()) {
        std::printf(
            "verdict: FAIL: fewer than two samples after the %.0f s warm-up "
            "(a longer --duration or a shorter --interval)\n",
            warmUpSeconds);
        return false;
    }
    long peakKb = first->rssKb, fdsMin = first->fds, fdsMax = first->fds;
    for (auto s = first; s != samples.end(); ++s) {
        peakKb = std::max(peakKb, s->rssKb);
        fdsMin = std::min(fdsMin, s->fds);
        fdsMax = std::max(fdsMax, s->fds);
    }
    const long growthKb = peakKb - first->rssKb;
    const bool rssOk = growthKb <= toleranceKb;
    const bool fdsOk = fdsMin == fdsMax;
    std::printf(
        "rss after warm-up (%.0f s): %ld KiB at first, %ld KiB at most: %+ld KiB "
        "(tolerance %ld KiB): %s\n",
        first->seconds, first->rssKb, peakKb, growthKb, toleranceKb, rssOk ? "ok" : "GROWS");
    std::printf("open fds after warm-up: %ld..%ld: %s\n", fdsMin, fdsMax,
                fdsOk ? "constant" : "CHANGE");
    std::printf("verdict: %s\n", rssOk && fdsOk ? "PASS" : "FAIL");
    return rssOk && fdsOk;
}

PipelineConfig soakConfig(ArgParser& args) {
    PipelineConfig config;
    if (const auto file = args.value("config")) config = loadPipelineConfig(*file);
    if (config.logLevel && !std::getenv("MARQ_LOG_LEVEL")) setLogLevel(*config.logLevel);
    if (!args.positionals().empty()) {
        config.source.path = args.positionals().front();
        config.source.kind = capture::recordingKind(config.source.path);
    } else if (config.source.path.empty() || config.source.kind == capture::SourceKind::Demo) {
        config.source.kind = capture::SourceKind::Y4m;
        config.source.path = synth::ensureDemoVideo();
        config.tracker.markerSizeM = synth::demoMarkerSizeM();
    }
    if (config.source.live())
        throw args.usageError("a soak replays a recording (y4m or raw), not a camera");
    if (!config.calibration) {
        const std::filesystem::path beside = synth::synthOutputsFor(config.source.path).calibration;
        if (std::filesystem::exists(beside)) config.calibration = beside;
    }
    // The full pipeline, in software, for as long as asked: nothing written.
    config.source.loop = true;
    config.source.pacing = capture::Pacing::AsFastAsPossible;
    config.compositor.enabled = true;
    config.compositor.backend = "software";
    config.output.reset();
    config.statsFile.reset();
    config.detectionsFile.reset();
    config.maxFrames = -1;
    return config;
}

}  // namespace

int commandSoak(int argc, char** argv) {
    ArgParser args("marq soak",
                   "Replays a recording round and round through the device pipeline (marqd's\n"
                   "frame loop, software compositor) for --duration seconds, printing every\n"
                   "--interval seconds the resident memory, the open descriptors and each\n"
                   "stage's p99 over the interval. The verdict covers the run after its\n"
                   "first 20 % (the warm-up): resident memory may grow by at most\n"
                   "--rss-tolerance KiB and the descriptors must not change.");
    args.positional("VIDEO.y4m|VIDEO.raw", "the recording (default: the demo video)", false);
    args.option("config", "FILE", "pipeline configuration (YAML, see docs/config.md)")
        .shortName('c');
    args.numberOption("duration", "SECONDS", "how long to run (default 300)", 1, 30 * 86400);
    args.numberOption("interval", "SECONDS", "one row this often (default: a tenth of the run)",
                      0.1, 86400);
    args.integerOption("rss-tolerance", "KIB", "growth allowed after the warm-up (default 1024)",
                       0);
    args.epilog("Exit status 1 when memory grows or descriptors change after the warm-up.");
    if (!args.parse(argc, argv)) return kExitOk;

    const double duration = args.number("duration", 300);
    const double interval = args.number("interval", duration / 10);
    const long toleranceKb = args.integer("rss-tolerance", 1024);
    const PipelineConfig config = soakConfig(args);

    Pipeline pipeline = buildPipeline(config);
    RunStats stats;
    FrameLoop loop(*pipeline.source, *pipeline.tracker, pipeline.compositor.get(), nullptr, stats);
    loop.setScene(pipeline.scene.get());
    loop.setMarkerCubes(pipeline.markerCubes.get());
    loop.setUi(pipeline.ui.get());
    std::printf("marq soak %s for %.0f s, a row every %.1f s\n",
                pipeline.source->describe().c_str(), duration, interval);

    const std::int64_t start = monotonicNs();
    const auto durationNs = static_cast<std::int64_t>(duration * 1e9);
    const auto intervalNs = static_cast<std::int64_t>(interval * 1e9);
    std::int64_t nextRow = start + intervalNs;
    SoakReport report(start, stats);
    EventLoop events;
    events.stopOnSignals();
    RunHooks hooks;
    hooks.events = &events;
    hooks.afterFrame = [&](std::uint64_t) {
        const std::int64_t now = monotonicNs();
        if (now < nextRow) return;
        report.row(now);
        nextRow += intervalNs;
        if (now - start >= durationNs) events.requestStop();
    };
    runLoop(loop, *pipeline.source, events, hooks, -1);
    stats.setWallTime(start, monotonicNs());
    stats.setCapture(pipeline.source->captureCounters());
    std::fputs(stats.toTable().c_str(), stdout);
    return verdict(report.samples(), duration * 0.2, toleranceKb) ? kExitOk : kExitFailure;
}

}  // namespace marq::app
