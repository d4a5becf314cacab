#include "marq/app/pipeline.h"

#include <cmath>

#include "marq/base/calibration.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/capture/raw_recording.h"
#include "marq/capture/rotating_source.h"
#include "marq/capture/y4m_source.h"
#include "marq/gfx/scene_file.h"

namespace marq::app {

namespace {

std::unique_ptr<capture::FrameSource> turned(std::unique_ptr<capture::FrameSource> camera,
                                             int degrees) {
    if (degrees == 0) return camera;
    MARQ_LOG(Notice) << camera->describe() << ": turning every frame by " << degrees
                     << " degrees (the camera cannot): one copying pass per frame";
    return std::make_unique<capture::RotatingSource>(std::move(camera), degrees);
}

}  // namespace

std::unique_ptr<capture::FrameSource> openSource(const SourceConfig& config) {
    if (config.type == "v4l2")
        return turned(std::make_unique<capture::V4l2Source>(config.v4l2), config.turnDegrees);
    if (config.type == "libcamera") {
#ifdef MARQ_WITH_LIBCAMERA
        return turned(std::make_unique<capture::LibcameraSource>(config.libcamera),
                      config.turnDegrees);
#else
        throw Error(
            "source.type libcamera: this build has no libcamera backend "
            "(configure with MARQ_WITH_LIBCAMERA=ON and libcamera-dev)");
#endif
    }
    if (config.path.empty()) throw Error("no video source given (source.path or VIDEO)");
    if (config.type == "y4m")
        return std::make_unique<capture::Y4mSource>(config.path, config.pacing, config.loop);
    if (config.type == "raw")
        return std::make_unique<capture::RawSource>(config.path, config.pacing, config.loop);
    throw Error("unknown source type '" + config.type + "' (known: y4m, raw, v4l2, libcamera)");
}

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

Pipeline buildPipeline(const PipelineConfig& config) {
    Pipeline pipeline;
    pipeline.source = openSource(config.source);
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

    if (config.compose) {
        gfx::CompositorConfig compositorConfig;
        compositorConfig.backend = config.compositorBackend;
        compositorConfig.device = config.compositorDevice;
        compositorConfig.planes = config.compositorPlanes;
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
        if (config.ui || config.profiling) {
            gfx::ui::ScreenOptions options;
            options.width = info.width;
            options.height = info.height;
            options.profiling = config.profiling;
            if (config.font) options.font = *config.font;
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
