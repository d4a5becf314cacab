// Both backends' cameras together, and the choice source.type auto makes.

#include "marq/capture/camera_list.h"

#include <algorithm>

#include "libcamera/open_libcamera.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/capture/v4l2_source.h"

namespace marq::capture {
namespace {

bool offersOneOf(const CameraInfo& camera, const std::vector<PixelFormat>& wanted) {
    return std::any_of(camera.formats.begin(), camera.formats.end(), [&](const CameraFormat& f) {
        return f.readAs && std::find(wanted.begin(), wanted.end(), *f.readAs) != wanted.end();
    });
}

std::string whyNot(const CameraInfo& camera, const std::vector<PixelFormat>& wanted) {
    if (!camera.canStream) return camera.problem;
    if (!offersOneOf(camera, wanted)) return "offers none of source.formats";
    return {};
}

// libcamera's cameras, or none when its camera manager cannot start (the
// V4L2 nodes are still worth listing and opening): logged, not thrown.
std::vector<CameraInfo> libcameraCamerasOrNone() {
    try {
        return listLibcameraCameras();
    } catch (const Error& e) {
        MARQ_LOG(Warning) << e.what() << "; looking at V4L2 nodes only";
        return {};
    }
}

}  // namespace

std::vector<CameraInfo> listCameras() {
    std::vector<CameraInfo> cameras = libcameraCamerasOrNone();
    for (CameraInfo& c : listV4l2Cameras()) cameras.push_back(std::move(c));
    return cameras;
}

SourceConfig firstCamera(const SourceConfig& config) {
    SourceConfig chosen = config;
    const std::vector<CameraInfo> libcameras = libcameraCamerasOrNone();
    if (!libcameras.empty()) {
        chosen.kind = SourceKind::Libcamera;
        chosen.camera.camera = libcameras.front().id;
        MARQ_LOG(Notice) << "source auto: libcamera camera '" << libcameras.front().id << "' ("
                         << libcameras.front().card << "), the first of " << libcameras.size();
        return chosen;
    }
    std::string seen;
    for (const CameraInfo& camera : listV4l2Cameras()) {
        const std::string problem = whyNot(camera, config.camera.formats);
        if (problem.empty()) {
            chosen.kind = SourceKind::V4l2;
            chosen.camera.device = camera.id;
            MARQ_LOG(Notice) << "source auto: " << camera.id << " (" << camera.card << ", "
                             << camera.driver << ")";
            return chosen;
        }
        seen += (seen.empty() ? "" : "; ") + camera.id + ": " + problem;
    }
    const std::string looked = libcameraAvailable() ? "libcamera has none, " : "";
    throw Error("source.type auto: no camera that can stream (" + looked +
                (seen.empty() ? "no V4L2 capture node in /dev" : seen) +
                "); `marq cameras` lists what there is");
}

}  // namespace marq::capture
