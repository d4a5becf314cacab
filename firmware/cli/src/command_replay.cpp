#include <unistd.h>

#include <cstdio>

#include "commands.h"
#include "marq/app/run.h"
#include "marq/base/clock.h"
#include "marq/base/command_line.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/synth/demo_video.h"
#include "marq/synth/recorder.h"

namespace marq::app {

int commandReplay(int argc, char** argv) {
    ArgParser args("marq replay",
                   "Runs the device pipeline (video, tracking, render, overlay, present) on a\n"
                   "recorded video and prints per-stage timings. Without VIDEO it replays the\n"
                   "built-in demo (rendered on first use) into out/demo/. Options override the\n"
                   "configuration file. A calibration VIDEO's-stem.calib.yaml beside the video\n"
                   "is used when --calib is not given.");
    args.positional("VIDEO.y4m|VIDEO.raw", "the recorded video (default: the demo)", false);
    args.option("config", "FILE", "pipeline configuration (YAML, see docs/config.md)")
        .shortName('c');
    args.option("calib", "FILE", "camera calibration (OpenCV or ROS YAML)");
    args.numberOption("size", "METRES", "marker edge (black square) for poses and cubes");
    args.option("out", "FILE.y4m|DIR", "write composited frames: a Y4M video or a PNG directory")
        .shortName('o');
    args.option("stats", "FILE.json", "write frames, fps, per-stage p50/p95 ms, markers per frame");
    args.option("detections", "FILE.jsonl", "write detections, one JSON line per frame");
    args.integerOption("max-frames", "N", "stop after N frames", 0);
    args.option("ui", "FILE.xml", "2D widget layer: a UI file (docs/widgets.md)");
    args.flag("profiling", "draw fps and per-stage milliseconds on the picture");
    args.flag("realtime", "pace frames at the video's frame rate");
    args.flag("loop", "restart the video at its end (until interrupted or --max-frames)");
    args.flag("no-compose", "tracking only: no compositing, no output frames");
    if (!args.parse(argc, argv)) return kExitOk;

    PipelineConfig config;
    if (const auto file = args.value("config")) config = loadPipelineConfig(*file);
    if (config.logLevel && !std::getenv("MARQ_LOG_LEVEL")) setLogLevel(*config.logLevel);

    const bool demo =
        args.positionals().empty() && (config.source.kind == capture::SourceKind::Demo ||
                                       (!config.source.live() && config.source.path.empty()));
    if (demo) {
        config.source.kind = capture::SourceKind::Y4m;
        config.source.path = ensureDemoVideo();
        config.tracker.markerSizeM = synth::demoMarkerSizeM();
        if (!args.has("out") && !config.output) config.output = "out/demo/composited.y4m";
        if (!args.has("stats") && !config.statsFile) config.statsFile = "out/demo/stats.json";
        MARQ_LOG(Notice) << "replaying the demo video " << config.source.path.string();
    } else if (!args.positionals().empty()) {
        config.source.path = args.positionals().front();
        config.source.kind = capture::recordingKind(config.source.path);
    }
    if (const auto calib = args.value("calib")) {
        config.calibration = *calib;
    } else if (!config.calibration) {
        const std::filesystem::path beside = synth::synthOutputsFor(config.source.path).calibration;
        if (std::filesystem::exists(beside)) {
            MARQ_LOG(Notice) << "using the calibration beside the video: " << beside.string();
            config.calibration = beside;
        }
    }
    if (args.has("size")) config.tracker.markerSizeM = args.number("size", 0);
    if (const auto out = args.value("out")) config.output = *out;
    if (const auto stats = args.value("stats")) config.statsFile = *stats;
    if (const auto detections = args.value("detections")) config.detectionsFile = *detections;
    if (args.has("max-frames")) config.maxFrames = args.integer("max-frames", -1);
    if (args.has("realtime")) config.source.pacing = capture::Pacing::RealTime;
    if (args.has("loop")) config.source.loop = true;
    if (args.has("no-compose")) config.compositor.enabled = false;
    if (const auto ui = args.value("ui")) config.ui = *ui;
    if (args.has("profiling")) config.display.profiling = true;

    const bool tty = ::isatty(STDERR_FILENO) != 0;
    std::int64_t lastProgress = monotonicNs();
    RunHooks hooks;
    hooks.afterFrame = [&](std::uint64_t done) {
        const std::int64_t now = monotonicNs();
        if (now - lastProgress < 1'000'000'000) return;
        lastProgress = now;
        std::fprintf(stderr, tty ? "\rmarq replay: frame %llu" : "marq replay: frame %llu\n",
                     static_cast<unsigned long long>(done));
    };
    const RunStats stats = runPipeline(config, hooks);
    if (tty) std::fputs("\r", stderr);
    std::fputs(stats.toTable().c_str(), stdout);
    if (config.output) std::printf("frames written to %s\n", config.output->c_str());
    if (config.statsFile) std::printf("stats written to %s\n", config.statsFile->c_str());
    return 0;
}

}  // namespace marq::app
