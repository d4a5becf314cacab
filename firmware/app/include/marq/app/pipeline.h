#pragma once
/// \file
/// Builds the rooms from a configuration and owns them for the run.

#include <memory>
#include <optional>

#include "marq/app/config.h"
#include "marq/app/ui_input.h"
#include "marq/base/camera_model.h"
#include "marq/capture/frame_source.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/frame_sink.h"
#include "marq/gfx/marker_content.h"
#include "marq/gfx/scene_graph.h"
#include "marq/gfx/ui.h"
#include "marq/track/tracker.h"

namespace marq::app {

struct Pipeline {
    std::unique_ptr<capture::FrameSource> source;
    std::optional<CameraModel> camera;  ///< scaled to the video size
    std::unique_ptr<track::Tracker> tracker;
    std::unique_ptr<gfx::Compositor> compositor;  ///< null when compose is off
    std::unique_ptr<gfx::FrameSink> sink;         ///< null without an output
    std::unique_ptr<gfx::scene::Scene> scene;     ///< null: a cube on every marker
    /// The cubes on the markers; null without a compositor, a calibration
    /// or a marker size.
    std::unique_ptr<gfx::MarkerScene> markerCubes;
    /// The 2D widget layer; null without `ui:` and display.profiling.
    std::unique_ptr<gfx::ui::Screen> ui;
    /// The board's keys and touch for the UI; null without `input:`.
    std::unique_ptr<UiInputSource> input;
};

/// Throws marq::Error naming what is wrong (file, key, option). A
/// source.type demo is the demo video first (withDemoVideo()).
Pipeline buildPipeline(const PipelineConfig& config);

/// `config` with a source.type demo turned into the y4m demo video
/// (rendered into the cache on first use, marq/synth/demo_video.h), its
/// calibration and marker size where the file gives none; other configs
/// as they are.
PipelineConfig withDemoVideo(PipelineConfig config);

/// The calibration for a video of width x height: scaled when the sizes
/// differ with the same aspect ratio; an error when the aspect differs.
CameraModel cameraForVideo(const CameraModel& calibration, int width, int height);

}  // namespace marq::app
