// `marq bench capture`: what a frame source costs per frame. For recorded
// video that is the cost of handing out a frame in place (it must not grow
// with the frame size: nothing is copied); for a camera it adds the wait for
// the driver, so the table also shows the delivered rate and the latency from
// dequeue to the consumer.

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "bench_common.h"
#include "commands.h"
#include "marq/app/config.h"
#include "marq/app/pipeline.h"
#include "marq/base/clock.h"
#include "marq/base/command_line.h"
#include "marq/base/error.h"
#include "marq/capture/frame_source.h"
#include "marq/capture/rotating_source.h"
#include "marq/capture/source_factory.h"

namespace marq::app {
namespace {

struct CaptureRun {
    std::string source;
    std::string format;
    int width = 0, height = 0;
    std::uint64_t frames = 0;
    std::uint64_t sequenceGaps = 0;
    double fps = 0;
    double nextP50Us = 0, nextP95Us = 0, nextMaxUs = 0;
    double latencyP50Us = 0, latencyP95Us = 0;  ///< dequeue to consumer, live sources
    bool live = false;
    std::uint32_t checksum = 0;  ///< keeps the luminance reads from being optimised away
};

CaptureRun measure(const capture::SourceConfig& config, long maxFrames, int passes,
                   int rotateDegrees) {
    CaptureRun run;
    std::vector<double> nextUs, latencyUs;
    nextUs.reserve(4096);
    latencyUs.reserve(4096);
    const std::int64_t start = monotonicNs();
    for (int pass = 0; pass < passes; ++pass) {
        std::unique_ptr<capture::FrameSource> source = capture::openSource(config);
        if (rotateDegrees != 0)
            source = std::make_unique<capture::RotatingSource>(std::move(source), rotateDegrees);
        const auto& info = source->info();
        run.source = source->describe();
        run.format = std::string(capture::pixelFormatName(info.format));
        run.width = info.width;
        run.height = info.height;
        run.live = info.frameCount < 0;
        capture::FrameRef frame;
        std::uint64_t expected = 0;
        for (long n = 0; maxFrames < 0 || n < maxFrames; ++n) {
            const std::int64_t before = monotonicNs();
            if (!nextFrame(*source, frame)) break;
            const std::int64_t after = monotonicNs();
            nextUs.push_back(static_cast<double>(after - before) * 1e-3);
            if (frame->dequeuedNs > 0)
                latencyUs.push_back(static_cast<double>(after - frame->dequeuedNs) * 1e-3);
            // A camera's own numbering shows what it lost; a file's is marq's.
            const std::uint64_t sequence = frame->captureSequence >= 0
                                               ? static_cast<std::uint64_t>(frame->captureSequence)
                                               : frame->sequence;
            if (sequence != expected) ++run.sequenceGaps;
            expected = sequence + 1;
            // One sample per row: what any consumer does first, and proof the
            // buffer is mapped, without turning the benchmark into a memory test.
            const auto& luma = frame->luma();
            for (int y = 0; y < frame->height; y += 16) run.checksum += luma.data[y * luma.stride];
            ++run.frames;
        }
    }
    const double seconds = static_cast<double>(monotonicNs() - start) * 1e-9;
    run.fps = seconds > 0 ? static_cast<double>(run.frames) / seconds : 0;
    run.nextP50Us = percentileOf(nextUs, 0.50);
    run.nextP95Us = percentileOf(nextUs, 0.95);
    run.nextMaxUs = nextUs.empty() ? 0 : nextUs.back();
    run.latencyP50Us = percentileOf(latencyUs, 0.50);
    run.latencyP95Us = percentileOf(latencyUs, 0.95);
    return run;
}

}  // namespace

int benchCapture(int argc, char** argv) {
    ArgParser args("marq bench capture",
                   "Measures what a frame source costs per frame: the time next() takes to hand\n"
                   "out a frame (in place, so it should not depend on the frame size), the rate\n"
                   "it delivers at, sequence gaps (dropped frames), and for cameras the latency\n"
                   "from the driver's dequeue to the consumer. Inputs are recorded videos (.y4m,\n"
                   ".raw) and/or the source of a pipeline configuration (a V4L2 camera).\n"
                   "Without inputs it measures the built-in demo video.");
    args.positional("INPUT", "recorded videos to measure", false, true);
    args.option("config", "FILE", "also measure this configuration's source (e.g. a camera)");
    args.integerOption("frames", "N", "frames per run (default: the whole video; 300 for cameras)");
    args.integerOption("passes", "N", "times each recorded video is read (default 5)");
    args.integerOption("rotate", "DEG",
                       "turn every frame by 90, 180 or 270 degrees, as for a camera that cannot "
                       "(the cost shows in next())");
    if (!args.parse(argc, argv)) return kExitOk;

    const long frames = args.integer("frames", -1);
    const long passes = args.integer("passes", 5);
    if (passes < 1) throw args.usageError("marq bench capture: --passes must be at least 1");
    const int rotate = capture::checkedQuarterTurn(static_cast<int>(args.integer("rotate", 0)));

    std::vector<capture::SourceConfig> sources;
    for (const auto& input : args.positionals()) {
        capture::SourceConfig source;
        source.path = input;
        source.kind = capture::recordingKind(source.path);
        sources.push_back(source);
    }
    if (const auto file = args.value("config")) sources.push_back(loadPipelineConfig(*file).source);
    if (sources.empty()) {
        capture::SourceConfig demo;
        demo.path = ensureDemoVideo();
        sources.push_back(demo);
    }

    std::fputs(benchHeader("capture", argc, argv).c_str(), stdout);
    std::printf(
        "\n| source | format | size | frames | fps | next() p50 µs | p95 µs | max µs |"
        " gaps | dequeue→consumer p50 µs | p95 µs |\n");
    std::printf("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const auto& source : sources) {
        const bool live = source.live();
        const CaptureRun run = measure(source, live && frames < 0 ? 300 : frames,
                                       live ? 1 : static_cast<int>(passes), rotate);
        std::string latency = "-", latency95 = "-";
        if (run.live) {
            char buf[32];
            std::snprintf(buf, sizeof buf, "%.1f", run.latencyP50Us);
            latency = buf;
            std::snprintf(buf, sizeof buf, "%.1f", run.latencyP95Us);
            latency95 = buf;
        }
        std::printf("| %s | %s | %dx%d | %llu | %.0f | %.2f | %.2f | %.1f | %llu | %s | %s |\n",
                    run.source.c_str(), run.format.c_str(), run.width, run.height,
                    static_cast<unsigned long long>(run.frames), run.fps, run.nextP50Us,
                    run.nextP95Us, run.nextMaxUs, static_cast<unsigned long long>(run.sequenceGaps),
                    latency.c_str(), latency95.c_str());
        if (run.frames == 0) throw Error("marq bench capture: " + run.source + " gave no frames");
    }
    return 0;
}

}  // namespace marq::app
