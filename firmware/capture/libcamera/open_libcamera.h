#pragma once
/// \file
/// The libcamera backend as the source factory sees it: defined by
/// open_libcamera.cpp in builds with libcamera, by libcamera_unavailable.cpp
/// (an error saying how to get it) in builds without.

#include <memory>

#include "marq/capture/camera_config.h"
#include "marq/capture/frame_source.h"

namespace marq::capture {

/// True when this build has the libcamera backend.
bool libcameraAvailable();

/// A LibcameraSource for `camera`; throws marq::Error (no camera, a refused
/// setting, or no libcamera in this build).
std::unique_ptr<FrameSource> openLibcameraSource(const CameraConfig& camera);

}  // namespace marq::capture
