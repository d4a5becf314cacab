#pragma once
/// \file
/// Runs a configured pipeline to the end of its stream (or until asked to
/// stop): shared by `marq replay` and marqd so both run the same loop.

#include <cstdint>
#include <functional>

#include "marq/app/config.h"
#include "marq/app/frame_loop.h"
#include "marq/app/stats.h"

namespace marq::app {

struct RunHooks {
    std::function<void()> afterFirstFrame;          ///< e.g. sd_notify READY=1
    std::function<bool()> shouldStop;               ///< polled once per frame
    std::function<void(std::uint64_t)> afterFrame;  ///< frames done so far
    /// The shared state's part of each frame (marqd's DeviceState); may be null.
    FrameNetwork* network = nullptr;
    /// What the player did in the UI (button actions, ring picks, closed dialogs).
    UiEventObserver uiEvents;
};

/// Builds the pipeline, runs it, writes the configured outputs (frames,
/// detections, stats) and returns the statistics. Throws marq::Error.
RunStats runPipeline(const PipelineConfig& config, const RunHooks& hooks);

}  // namespace marq::app
