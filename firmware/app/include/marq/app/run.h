#pragma once
/// \file
/// Runs a configured pipeline to the end of its stream (or until asked to
/// stop): shared by `marq replay` and marqd so both run the same loop.
///
/// The loop owns its clock, not the camera: one EventLoop wait covers the
/// source's descriptor (capture::FrameSource::waitFd), a 100 ms timer and
/// the stop eventfd. A wait ends with a frame (run through the pipeline),
/// a tick (telemetry and the "camera lost" picture while no frame comes) or
/// a stop. Progress — a frame, or the source's attempt to reopen a lost
/// camera — is reported through RunHooks::progressed, never the timer: a
/// service watchdog fed from there trips when the pipeline hangs and stays
/// fed while the camera is away.

#include <chrono>
#include <cstdint>
#include <functional>

#include "marq/app/config.h"
#include "marq/app/frame_loop.h"
#include "marq/app/stats.h"
#include "marq/base/event_loop.h"

namespace marq::app {

/// The loop's timer: telemetry and the lost picture while no frame comes.
inline constexpr std::chrono::milliseconds kLoopTick{100};
/// The "camera lost" picture is presented again this often (ticks).
inline constexpr int kLostPictureTicks = 10;

struct RunHooks {
    std::function<void()> afterFirstFrame;          ///< e.g. sd_notify READY=1
    std::function<void(std::uint64_t)> afterFrame;  ///< frames done so far
    /// The loop made progress: a frame went through, or the source tried to
    /// reopen its lost device. Never called for a tick alone (marqd's
    /// watchdog).
    std::function<void()> progressed;
    /// The source's state changed (Streaming <-> Lost), e.g. for the
    /// service status text.
    std::function<void(capture::SourceState)> sourceStateChanged;
    /// The shared state's part of each frame (marqd's DeviceState); may be null.
    FrameNetwork* network = nullptr;
    /// What the player did in the UI (button actions, ring picks, closed dialogs).
    UiEventObserver uiEvents;
    /// Stops the loop (marqd: its stop eventfd, written by SIGTERM/SIGINT);
    /// null: runPipeline makes its own, which nothing stops.
    EventLoop* events = nullptr;
    /// debug.stall_after_frames: after this many frames the loop takes no
    /// more frames (a hung pipeline) while its timer runs on; 0: never.
    long stallAfterFrames = 0;
    /// debug.frame_delay_ms: the loop sleeps this long after each frame (a
    /// consumer slower than the camera, for drop tests); 0: never.
    std::chrono::milliseconds frameDelay{0};
};

/// The loop of runPipeline over an already built FrameLoop: waits on
/// `events` as described above until the stream ends, `maxFrames` frames
/// (negative: no limit) went through, or a stop is requested. Sets the
/// loop's timer. Returns the frames done.
std::uint64_t runLoop(FrameLoop& loop, capture::FrameSource& source, EventLoop& events,
                      const RunHooks& hooks, long maxFrames);

/// Builds the pipeline, runs it, writes the configured outputs (frames,
/// detections, stats) and returns the statistics. Throws marq::Error.
RunStats runPipeline(const PipelineConfig& config, const RunHooks& hooks);

}  // namespace marq::app
