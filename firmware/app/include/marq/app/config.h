#pragma once
/// \file
/// The pipeline configuration shared by `marq replay` (file + options) and
/// marqd (file). YAML; unknown keys and bad values are errors with the line.

#include <filesystem>
#include <optional>
#include <string>

#include "marq/base/log.h"
#include "marq/capture/frame_source.h"
#include "marq/capture/v4l2_source.h"
#include "marq/track/tracker.h"

namespace marq::app {

struct SourceConfig {
    std::string type = "y4m";    ///< "y4m" (recorded video) or "v4l2" (a camera)
    std::filesystem::path path;  ///< y4m
    capture::Pacing pacing = capture::Pacing::AsFastAsPossible;  ///< y4m
    bool loop = false;                                           ///< y4m
    capture::V4l2Config v4l2;                                    ///< v4l2
};

struct PipelineConfig {
    SourceConfig source;
    std::optional<std::filesystem::path> calibration;
    track::TrackerConfig tracker;  ///< camera is filled in from `calibration`
    std::string compositorBackend = "software";
    bool compose = true;                                  ///< false: tracking only
    std::optional<std::filesystem::path> output;          ///< .y4m file or PNG directory
    std::optional<std::filesystem::path> statsFile;       ///< JSON written at the end
    std::optional<std::filesystem::path> detectionsFile;  ///< JSON lines, one per frame
    long maxFrames = -1;  ///< stop after this many frames; -1 = no limit
    std::optional<LogLevel> logLevel;
};

/// Reads a YAML configuration (see docs/config.md). Relative paths in it are
/// relative to the file's directory. Throws marq::Error "FILE:LINE: ...".
PipelineConfig loadPipelineConfig(const std::filesystem::path& file);

}  // namespace marq::app
