#include "libcamera/open_libcamera.h"

#include "marq/capture/libcamera_source.h"

namespace marq::capture {

bool libcameraAvailable() { return true; }

std::unique_ptr<FrameSource> openLibcameraSource(const CameraConfig& camera) {
    LibcameraConfig config;
    static_cast<CameraConfig&>(config) = camera;
    return std::make_unique<LibcameraSource>(std::move(config));
}

}  // namespace marq::capture
