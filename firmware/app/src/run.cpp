#include "marq/app/run.h"

#include <fstream>
#include <thread>

#include "marq/app/frame_loop.h"
#include "marq/app/json_output.h"
#include "marq/app/pipeline.h"
#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "marq/base/log.h"

namespace marq::app {

namespace {

/// What the loop does between frames: the source's state, the lost
/// picture and the idle telemetry.
class IdleWork {
public:
    IdleWork(FrameLoop& loop, capture::FrameSource& source, const RunHooks& hooks)
        : loop_(loop), source_(source), hooks_(hooks) {}

    void frameDone() { framesSinceTick_ = true; }

    /// Once per wake-up with ticks.
    void tick() {
        const capture::SourceState state = source_.health().state;
        if (state != state_) {
            state_ = state;
            lostTicks_ = 0;
            if (state == capture::SourceState::Lost) {
                MARQ_LOG(Warning) << source_.describe()
                                  << ": camera lost; showing it until it "
                                     "is back";
            } else {
                MARQ_LOG(Notice) << source_.describe() << ": camera back; tracking again";
            }
            if (hooks_.sourceStateChanged) hooks_.sourceStateChanged(state);
        }
        if (state == capture::SourceState::Lost && lostTicks_++ % kLostPictureTicks == 0)
            loop_.showCameraLost();
        if (!framesSinceTick_ && hooks_.network != nullptr) hooks_.network->idle(state);
        framesSinceTick_ = false;
    }

private:
    FrameLoop& loop_;
    capture::FrameSource& source_;
    const RunHooks& hooks_;
    capture::SourceState state_ = capture::SourceState::Streaming;
    std::uint64_t lostTicks_ = 0;
    bool framesSinceTick_ = false;
};

}  // namespace

std::uint64_t runLoop(FrameLoop& loop, capture::FrameSource& source, EventLoop& events,
                      const RunHooks& hooks, long maxFrames) {
    events.setTick(kLoopTick);
    const std::size_t sourceSlot = events.watch(source.waitFd());
    IdleWork idle(loop, source, hooks);
    std::uint64_t attempts = source.health().reconnectAttempts;
    std::uint64_t done = 0;
    bool stalled = false;
    while (maxFrames < 0 || done < static_cast<std::uint64_t>(maxFrames)) {
        // The source's descriptor may change (a reconnected camera): asked
        // before every wait. Without one, a frame is always worth asking for.
        const int fd = stalled ? -1 : source.waitFd();
        events.rewatch(sourceSlot, fd);
        const Wakeup woke =
            events.wait(fd >= 0 || stalled ? EventLoop::kForever : std::chrono::milliseconds(0));
        if (woke.stop) {
            MARQ_LOG(Notice) << "stopping after " << done << " frames";
            break;
        }
        if (woke.ticks > 0) idle.tick();
        if (stalled || (fd >= 0 && !events.readable(sourceSlot))) continue;

        const capture::NextResult got = loop.step(std::chrono::milliseconds(0));
        if (got == capture::NextResult::Ended) break;
        const std::uint64_t nowAttempts = source.health().reconnectAttempts;
        if (nowAttempts != attempts) {
            attempts = nowAttempts;
            if (hooks.progressed) hooks.progressed();
        }
        if (got != capture::NextResult::Frame) continue;
        ++done;
        idle.frameDone();
        if (done == 1 && hooks.afterFirstFrame) hooks.afterFirstFrame();
        if (hooks.progressed) hooks.progressed();
        if (hooks.afterFrame) hooks.afterFrame(done);
        if (hooks.frameDelay.count() > 0) std::this_thread::sleep_for(hooks.frameDelay);
        if (hooks.stallAfterFrames > 0 &&
            done == static_cast<std::uint64_t>(hooks.stallAfterFrames)) {
            // A hung pipeline, for watchdog tests: no frames and no progress
            // from now on, while the timer ticks and a stop still works.
            MARQ_LOG(Warning) << "debug.stall_after_frames: stalling after " << done
                              << " frames (no more frames or watchdog pings)";
            stalled = true;
        }
    }
    return done;
}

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
                                             frame.height, 0.0, found, frame.captureSequence)
                       << '\n';
        });
    }

    const std::int64_t start = monotonicNs();
    EventLoop ownEvents;
    runLoop(loop, *pipeline.source, hooks.events != nullptr ? *hooks.events : ownEvents, hooks,
            config.maxFrames);
    stats.setWallTime(start, monotonicNs());
    stats.setCapture(pipeline.source->captureCounters());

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
