#include "marq/capture/source_factory.h"

#include <string>

#include "libcamera/open_libcamera.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/capture/camera_list.h"
#include "marq/capture/raw_recording.h"
#include "marq/capture/rotating_source.h"
#include "marq/capture/v4l2_source.h"
#include "marq/capture/y4m_source.h"

namespace marq::capture {
namespace {

std::unique_ptr<FrameSource> openCamera(const SourceConfig& config) {
    if (config.kind == SourceKind::Libcamera) return openLibcameraSource(config.camera);
    V4l2Config v4l2;
    static_cast<CameraConfig&>(v4l2) = config.camera;
    return std::make_unique<V4l2Source>(std::move(v4l2));
}

std::unique_ptr<FrameSource> turned(std::unique_ptr<FrameSource> camera, int degrees) {
    if (degrees == 0) return camera;
    MARQ_LOG(Notice) << camera->describe() << ": turning every frame by " << degrees
                     << " degrees (the camera cannot): one copying pass per frame";
    return std::make_unique<RotatingSource>(std::move(camera), degrees);
}

}  // namespace

std::unique_ptr<FrameSource> openSource(const SourceConfig& config) {
    switch (config.kind) {
        case SourceKind::V4l2:
        case SourceKind::Libcamera: return turned(openCamera(config), config.turnDegrees);
        case SourceKind::Auto: return openSource(firstCamera(config));
        case SourceKind::Demo:
            throw Error(
                "source.type demo: the demo video is put in by the program that runs the "
                "pipeline (marqd, marq replay); give this program a recording instead");
        case SourceKind::Y4m:
        case SourceKind::Raw: break;
    }
    if (config.path.empty()) throw Error("no video source given (source.path or VIDEO)");
    if (config.kind == SourceKind::Raw)
        return std::make_unique<RawSource>(config.path, config.pacing, config.loop);
    return std::make_unique<Y4mSource>(config.path, config.pacing, config.loop);
}

std::vector<SourceKind> availableSourceKinds() {
    std::vector<SourceKind> kinds{SourceKind::Y4m, SourceKind::Raw, SourceKind::V4l2};
    if (libcameraAvailable()) kinds.push_back(SourceKind::Libcamera);
    kinds.push_back(SourceKind::Auto);
    return kinds;
}

}  // namespace marq::capture
