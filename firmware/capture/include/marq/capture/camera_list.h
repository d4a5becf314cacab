#pragma once
/// \file
/// The cameras of this machine, found by what they can do: V4L2 video nodes
/// whose device capabilities (VIDIOC_QUERYCAP) say video capture, single- or
/// multi-planar, and libcamera's cameras in builds with libcamera. `marq
/// cameras` prints them with their formats, frame sizes and rates
/// (VIDIOC_ENUM_FMT, _FRAMESIZES, _FRAMEINTERVALS; libcamera's viewfinder
/// stream formats); `source.type: auto` opens the first that can stream
/// (firstCamera()).
///
/// Thread: any; every call opens the devices it asks and closes them before
/// it returns (nothing is kept open, no stream is started). Allocation: yes,
/// start-up only. Only one libcamera CameraManager may exist in a process:
/// do not call these while a LibcameraSource is open.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "marq/capture/frame.h"
#include "marq/capture/source_config.h"

namespace marq::capture {

/// One frame size of a format, with the frame rates offered at it.
struct CameraMode {
    int width = 0;  ///< a discrete size, or the largest of a range
    int height = 0;
    /// A stepwise or continuous range ("16x16..1920x1080 step 8x8"), empty
    /// for a discrete size.
    std::string range;
    /// Frame rates in frames per second as the driver lists them ("30",
    /// "7.5", a range "1..60"); empty when it lists none (libcamera: the
    /// pipeline chooses).
    std::vector<std::string> rates;
};

struct CameraFormat {
    std::string name;                   ///< the fourcc ("YUYV", "NV12") or libcamera's name
    std::string description;            ///< the driver's ("YUYV 4:2:2"); empty for libcamera
    std::optional<PixelFormat> readAs;  ///< the format marq reads it as; none: not read
    std::vector<CameraMode> modes;
};

struct CameraInfo {
    SourceKind kind = SourceKind::V4l2;  ///< V4l2 or Libcamera
    /// What the configuration names it by: the node (source.device) or
    /// libcamera's camera id (source.camera_id).
    std::string id;
    std::string driver;  ///< V4L2 driver; "libcamera VERSION"
    std::string card;    ///< V4L2 card; libcamera's Model property, else the id
    std::string bus;     ///< V4L2 bus_info; libcamera's Location property ("front", ...)
    /// "video-capture", "video-capture-mplane", "streaming", "read-write", ...
    /// (V4L2 device capabilities); libcamera cameras: "libcamera".
    std::vector<std::string> capabilities;
    /// Opens, offers video capture with streaming I/O and at least one format
    /// marq reads; `problem` says why not.
    bool canStream = false;
    std::string problem;
    std::vector<CameraFormat> formats;
};

/// Every V4L2 node `directory`/video* that captures video (device caps
/// VIDEO_CAPTURE or VIDEO_CAPTURE_MPLANE, not memory-to-memory), in node
/// order (video2 before video10). A node that cannot be opened is listed
/// with its errno in `problem`; nodes that only output, encode or carry
/// metadata are left out.
std::vector<CameraInfo> listV4l2Cameras(const std::filesystem::path& directory = "/dev");

/// libcamera's cameras in its order; empty in a build without libcamera.
/// Throws marq::Error when the camera manager cannot start.
std::vector<CameraInfo> listLibcameraCameras();

/// libcamera's cameras first (CSI sensors are cameras only through it;
/// UVC ones appear in both lists), then the V4L2 nodes. A camera manager
/// that cannot start is logged (warning) and the V4L2 nodes are listed alone.
std::vector<CameraInfo> listCameras();

/// `config` (source.type auto) with the first camera that can stream put
/// in: a libcamera camera when the build has libcamera and it lists one,
/// else the first V4L2 node that captures, streams and offers one of
/// config.camera.formats (libcamera failing to start is logged, as in
/// listCameras()). The result's kind is Libcamera or V4l2. Throws
/// marq::Error listing what was found and why none fits ("no camera: ...").
SourceConfig firstCamera(const SourceConfig& config);

}  // namespace marq::capture
