#pragma once
// The libcamera API calls that changed between Debian's 0.0.3 and current
// releases, behind one function each (../shared notes: dependencies.md, 2).
// A new libcamera release should only need changes here.

#include <libcamera/libcamera.h>
#include <libcamera/version.h>

#include <memory>

namespace marq::capture::compat {

constexpr int kLibcameraVersion =
    LIBCAMERA_VERSION_MAJOR * 10000 + LIBCAMERA_VERSION_MINOR * 100 + LIBCAMERA_VERSION_PATCH;

// v0.1.0 takes a Span<const StreamRole>; 0.0.x a const StreamRoles& (vector).
inline std::unique_ptr<libcamera::CameraConfiguration> viewfinderConfiguration(
    libcamera::Camera& camera) {
#if LIBCAMERA_VERSION_MAJOR == 0 && LIBCAMERA_VERSION_MINOR < 1
    return camera.generateConfiguration(libcamera::StreamRoles{libcamera::StreamRole::Viewfinder});
#else
    return camera.generateConfiguration({libcamera::StreamRole::Viewfinder});
#endif
}

// The requested orientation as a transform of the sensor image.
inline libcamera::Transform transformFor(bool rotate180, bool horizontalFlip, bool verticalFlip) {
    libcamera::Transform t = libcamera::Transform::Identity;
    if (rotate180) t = t * libcamera::Transform::Rot180;
    if (horizontalFlip) t = t * libcamera::Transform::HFlip;
    if (verticalFlip) t = t * libcamera::Transform::VFlip;
    return t;
}

// v0.2.0 replaced CameraConfiguration::transform by ::orientation.
inline void setTransform(libcamera::CameraConfiguration& configuration, libcamera::Transform t) {
#if LIBCAMERA_VERSION_MAJOR == 0 && LIBCAMERA_VERSION_MINOR < 2
    configuration.transform = t;
#else
    configuration.orientation = libcamera::Orientation::Rotate0 * t;
#endif
}

inline bool hasTransform(const libcamera::CameraConfiguration& configuration,
                         libcamera::Transform t) {
#if LIBCAMERA_VERSION_MAJOR == 0 && LIBCAMERA_VERSION_MINOR < 2
    return configuration.transform == t;
#else
    return configuration.orientation == libcamera::Orientation::Rotate0 * t;
#endif
}

}  // namespace marq::capture::compat
