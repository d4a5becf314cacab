#include "marq/app/run.h"

#include <fstream>

#include "marq/app/frame_loop.h"
#include "marq/app/json_output.h"
#include "marq/app/pipeline.h"
#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "marq/base/log.h"

namespace marq::app {

RunStats runPipeline(const PipelineConfig& config, const RunHooks& hooks) {
    Pipeline pipeline = buildPipeline(config);
    const capture::StreamInfo& info = pipeline.source->info();
    RunStats stats(info.frameCount > 0 && !config.source.loop
                       ? static_cast<std::size_t>(info.frameCount)
                       : 4096);
    FrameLoop loop(*pipeline.source, *pipeline.tracker, pipeline.compositor.get(),
                   pipeline.sink.get(), stats);
    loop.setNetwork(hooks.network);
    loop.setScene(pipeline.scene.get());
    loop.setMarkerCubes(pipeline.markerCubes.get());
    loop.setUi(pipeline.ui.get());
    loop.setInput(pipeline.input.get());
    if (hooks.uiEvents) loop.setUiEventObserver(hooks.uiEvents);

    std::ofstream detections;
    std::filesystem::path detectionsTmp;
    if (config.detectionsFile) {
        if (config.detectionsFile->has_parent_path())
            std::filesystem::create_directories(config.detectionsFile->parent_path());
        detectionsTmp = config.detectionsFile->string() + ".partial";
        detections.open(detectionsTmp, std::ios::trunc);
        if (!detections) throw Error::inFile(detectionsTmp, "cannot create detections file");
        const std::string name = config.source.path.string();
        loop.setObserver([&detections, name](const capture::Frame& frame,
                                             std::span<const track::Detection> found) {
            detections << detectionsJsonLine(name, static_cast<long>(frame.sequence), frame.width,
                                             frame.height, 0.0, found)
                       << '\n';
        });
    }

    const std::int64_t start = monotonicNs();
    std::uint64_t done = 0;
    while (config.maxFrames < 0 || done < static_cast<std::uint64_t>(config.maxFrames)) {
        if (hooks.shouldStop && hooks.shouldStop()) {
            MARQ_LOG(Notice) << "stopping after " << done << " frames";
            break;
        }
        if (!loop.runFrame()) break;
        ++done;
        if (done == 1 && hooks.afterFirstFrame) hooks.afterFirstFrame();
        if (hooks.afterFrame) hooks.afterFrame(done);
    }
    stats.setWallTime(start, monotonicNs());

    if (pipeline.sink) pipeline.sink->close();
    if (config.detectionsFile) {
        detections.close();
        if (!detections) throw Error::inFile(detectionsTmp, "cannot write detections");
        std::filesystem::rename(detectionsTmp, *config.detectionsFile);
    }
    if (config.statsFile) stats.writeJson(*config.statsFile);
    return stats;
}

}  // namespace marq::app
