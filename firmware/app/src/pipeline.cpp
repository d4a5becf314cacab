#include "marq/app/pipeline.h"

#include <cmath>

#include "marq/base/calibration.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/capture/source_factory.h"
#include "marq/gfx/scene_file.h"
#include "marq/synth/demo_video.h"
#include "marq/synth/recorder.h"

namespace marq::app {

CameraModel cameraForVideo(const CameraModel& calibration, int width, int height) {
    if (calibration.width == width && calibration.height == height) return calibration;
    const double aspectCalib = static_cast<double>(calibration.width) / calibration.height;
    const double aspectVideo = static_cast<double>(width) / height;
    if (std::abs(aspectCalib - aspectVideo) > 1e-3) {
        throw Error("the calibration is for " + std::to_string(calibration.width) + "x" +
                    std::to_string(calibration.height) + " but the video is " +
                    std::to_string(width) + "x" + std::to_string(height) +
                    " (a different aspect ratio: recalibrate for this mode)");
    }
    MARQ_LOG(Notice) << "scaling the " << calibration.width << "x" << calibration.height
                     << " calibration to the " << width << "x" << height << " video";
    return calibration.scaledTo(width, height);
}

PipelineConfig withDemoVideo(PipelineConfig config) {
    if (config.source.kind != capture::SourceKind::Demo) return config;
    config.source.kind = capture::SourceKind::Y4m;
    config.source.path = synth::ensureDemoVideo();
    if (!config.calibration)
        config.calibration = synth::synthOutputsFor(config.source.path).calibration;
    if (!config.tracker.markerSizeM) config.tracker.markerSizeM = synth::demoMarkerSizeM();
    MARQ_LOG(Notice) << "source demo: " << config.source.path.string();
    return config;
}

Pipeline buildPipeline(const PipelineConfig& configured) {
    const PipelineConfig config = withDemoVideo(configured);
    Pipeline pipeline;
    pipeline.source = capture::openSource(config.source);
    const capture::StreamInfo& info = pipeline.source->info();
    MARQ_LOG(Info) << "source " << pipeline.source->describe() << ": " << info.width << "x"
                   << info.height << " " << capture::pixelFormatName(info.format);

    if (config.calibration) {
        pipeline.camera =
            cameraForVideo(loadCalibration(*config.calibration), info.width, info.height);
    }
    track::TrackerConfig trackerConfig = config.tracker;
    trackerConfig.camera = pipeline.camera;
    if (!pipeline.camera || !trackerConfig.markerSizeM) {
        MARQ_LOG(Notice) << "no " << (pipeline.camera ? "marker size" : "calibration")
                         << ": marker poses and the 3D scene are off";
    }
    pipeline.tracker = track::createTracker(trackerConfig);

    if (config.compositor.enabled) {
        gfx::CompositorConfig compositorConfig;
        compositorConfig.backend = config.compositor.backend;
        compositorConfig.device = config.compositor.device;
        compositorConfig.planes = config.compositor.planes;
        compositorConfig.width = info.width;
        compositorConfig.height = info.height;
        compositorConfig.camera = pipeline.camera;
        pipeline.compositor = gfx::createCompositor(compositorConfig);
        if (pipeline.camera && trackerConfig.markerSizeM) {
            // Cube edge = marker edge.
            pipeline.markerCubes = std::make_unique<gfx::MarkerScene>(*trackerConfig.markerSizeM);
        }
        if (config.scene) {
            pipeline.scene = gfx::scene::loadSceneFile(*config.scene,
                                                       {pipeline.camera, info.width, info.height});
        }
        if (config.ui || config.display.profiling) {
            gfx::ui::ScreenOptions options;
            options.width = info.width;
            options.height = info.height;
            options.profiling = config.display.profiling;
            if (config.display.font) options.font = *config.display.font;
            pipeline.ui = config.ui ? gfx::ui::Screen::load(*config.ui, options)
                                    : std::make_unique<gfx::ui::Screen>(options);
        }
        if (config.input.board) {
            if (!config.ui) {
                throw Error(
                    "input.board: keys and touch drive the widget layer, which needs "
                    "'ui: FILE'");
            }
            auto input =
                std::make_unique<EvdevUiInput>(hal::loadBoardFile(*config.input.board),
                                               config.input.devices, info.width, info.height);
            MARQ_LOG(Notice) << "input for the UI: " << input->describe();
            pipeline.input = std::move(input);
        }
        if (config.output) {
            pipeline.sink = gfx::createFrameSink(*config.output, info.width, info.height,
                                                 info.fpsNumerator > 0 ? info.fpsNumerator : 30,
                                                 info.fpsDenominator > 0 ? info.fpsDenominator : 1);
        }
    } else if (config.output) {
        throw Error(
            "an output was requested but compositing is disabled (compositor.enabled: false)");
    }
    return pipeline;
}

}  // namespace marq::app
