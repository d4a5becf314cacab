#pragma once
/// \file
/// One camera configuration for both camera backends (V4L2 and libcamera):
/// the `source:` keys a camera reads (docs/config.md). Each backend reads the
/// fields it knows; the ones marked "V4L2" or "libcamera" are refused by the
/// configuration for the other type. Backend-only tuning (timeouts) lives in
/// V4l2Config and LibcameraConfig, which extend this struct.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "marq/capture/frame.h"
#include "marq/capture/mode_selection.h"

namespace marq::capture {

struct CameraConfig {
    std::filesystem::path device = "/dev/video0";  ///< V4L2: the video node
    /// libcamera: camera id (as `cam -l` prints it), a substring of it, or its
    /// index ("0"); empty takes the first camera.
    std::string camera;
    int width = 640;  ///< wanted size; the closest mode is chosen (mode_selection.h)
    int height = 480;
    /// In order of preference; the first the camera offers (V4L2) or
    /// accepts unchanged (libcamera) is used. Planar luminance first: it
    /// reaches the tracker without any conversion; packed RGB last: it costs
    /// a table pass per frame (app::FrameLuma).
    std::vector<PixelFormat> formats{PixelFormat::Grey,  PixelFormat::Nv12,  PixelFormat::Yuv420,
                                     PixelFormat::Yuyv,  PixelFormat::Rgb24, PixelFormat::Bgr24,
                                     PixelFormat::Rgb565};
    int buffers = 4;  ///< 2..32
    /// V4L2: frame sizes to choose from instead of the ones the driver
    /// enumerates, for drivers that report modes they cannot deliver (or none).
    std::vector<FrameSize> modes;
    std::optional<int> fps;    ///< V4L2: frame interval request; driver default otherwise
    bool exportDmabuf = true;  ///< V4L2: VIDIOC_EXPBUF every plane (for KMS/EGL import)
    /// V4L2: V4L2_CID_EXPOSURE_ABSOLUTE, 100 µs units; sets manual exposure.
    std::optional<int> exposure;
    std::optional<int> gain;            ///< V4L2: V4L2_CID_GAIN
    bool lockAutoExposure = false;      ///< V4L2: V4L2_CID_3A_LOCK with V4L2_LOCK_EXPOSURE
    std::optional<int> exposureUs;      ///< libcamera: manual exposure (turns auto exposure off)
    std::optional<float> analogueGain;  ///< libcamera
    /// Orientation overrides for sensors mounted upside down or mirrored,
    /// applied by the camera (V4L2_CID_HFLIP / V4L2_CID_VFLIP, libcamera's
    /// transform), so frames still reach the tracker in place. 180 is both
    /// flips; quarter turns are SourceConfig::turnDegrees.
    int rotationDegrees = 0;  ///< 0 or 180
    bool horizontalFlip = false;
    bool verticalFlip = false;
};

}  // namespace marq::capture
