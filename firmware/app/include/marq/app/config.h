#pragma once
/// \file
/// The pipeline configuration shared by `marq replay` (file + options) and
/// marqd (file). YAML; unknown keys and bad values are errors with the line.
/// Each room reads its own section from its table (capture: source, track:
/// tracker, gfx: compositor and display, hal: input, net: state and dds);
/// the app composes them and reads the run's own keys. The same tables
/// write docs/config.md's reference.

#include <filesystem>
#include <optional>
#include <string>

#include "marq/base/log.h"
#include "marq/capture/source_config.h"
#include "marq/gfx/display_config.h"
#include "marq/hal/input_config.h"
#include "marq/net/state_config.h"
#include "marq/track/tracker.h"

namespace marq::app {

struct PipelineConfig {
    capture::SourceConfig source;
    std::optional<std::filesystem::path> calibration;
    track::TrackerConfig tracker;  ///< camera is filled in from `calibration`
    gfx::CompositorSettings compositor;
    std::optional<std::filesystem::path> output;          ///< .y4m file or PNG directory
    std::optional<std::filesystem::path> statsFile;       ///< JSON written at the end
    std::optional<std::filesystem::path> detectionsFile;  ///< JSON lines, one per frame
    long maxFrames = -1;  ///< stop after this many frames; -1 = no limit
    std::optional<LogLevel> logLevel;
    /// XML scene file drawn instead of the marker cubes (docs/scene.md).
    std::optional<std::filesystem::path> scene;
    /// XML UI file for the 2D widget layer (docs/widgets.md).
    std::optional<std::filesystem::path> ui;
    gfx::DisplaySettings display;
    hal::InputConfig input;
    net::StateConfig state;
    /// debug.stall_after_frames, a test aid: marqd's loop stops making
    /// progress after this many frames (no frames, no watchdog pings) so a
    /// board test can watch systemd's WatchdogSec restart it. -1: never.
    long stallAfterFrames = -1;
    /// debug.frame_delay_ms, a test aid: marqd sleeps this long after each
    /// frame, so a camera outruns it and drops frames. 0: never.
    long frameDelayMs = 0;
};

/// Reads a YAML configuration (see docs/config.md). Relative paths in it are
/// relative to the file's directory. Throws marq::Error "FILE:LINE: ...".
PipelineConfig loadPipelineConfig(const std::filesystem::path& file);

/// The reference part of docs/config.md: every section's table of keys,
/// value types, defaults and meanings, as Markdown.
std::string pipelineConfigReference();

}  // namespace marq::app
