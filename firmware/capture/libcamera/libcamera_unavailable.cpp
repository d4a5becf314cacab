// The libcamera backend in a build without libcamera: the factory still
// knows the name, and asking for it says how to get it.

#include "libcamera/open_libcamera.h"
#include "marq/base/error.h"
#include "marq/capture/camera_list.h"

namespace marq::capture {

bool libcameraAvailable() { return false; }

std::unique_ptr<FrameSource> openLibcameraSource(const CameraConfig& /*camera*/) {
    throw Error(
        "source.type libcamera: this build has no libcamera backend "
        "(configure with MARQ_WITH_LIBCAMERA=ON and libcamera-dev)");
}

std::vector<CameraInfo> listLibcameraCameras() { return {}; }

}  // namespace marq::capture
