#pragma once
/// \file
/// Frames from a camera through libcamera (the only way to reach the ISPs of
/// Raspberry Pi class boards; on the emulated board, vimc).
///
/// Buffers are allocated by libcamera (FrameBufferAllocator), mapped once,
/// and handed out in place through a FramePool: a frame's FrameRef holds the
/// request, and releasing the last reference queues the request again (from
/// the source's own thread, because libcamera allocates while queueing). The
/// camera completes requests on libcamera's thread; next() takes the newest
/// completed one and re-queues older ones at once (counted as dropped), so a
/// slow consumer never holds the sensor up.
///
/// Every format is handed out in place. Luminance formats (R8, NV12, YUV420)
/// reach the tracker without a copy; packed RGB (DRM BGR888 = marq rgb24,
/// RGB888 = bgr24, RGB565; vimc offers only RGB) is converted to luminance
/// at the capture-to-track boundary (app::FrameLuma), one table pass per frame.
///
/// Compiled only with MARQ_WITH_LIBCAMERA; version differences of the
/// libcamera API are confined to libcamera/libcamera_compat.h.

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "marq/capture/camera_config.h"
#include "marq/capture/frame_source.h"

namespace marq::capture {

/// The camera configuration as libcamera reads it (camera, size, formats,
/// buffers, orientation, exposureUs, analogueGain).
struct LibcameraConfig : CameraConfig {
    std::chrono::milliseconds frameTimeout{3000};  ///< no frame for this long is an error
};

struct LibcameraCounters {
    std::uint64_t frames = 0;   ///< delivered by next()
    std::uint64_t dropped = 0;  ///< completed but superseded by a newer frame
};

class LibcameraSource final : public FrameSource {
public:
    /// Starts the camera manager, acquires and configures the camera and
    /// starts streaming. Throws marq::Error naming the camera and what failed
    /// (no cameras, no match for config.camera, a rejected configuration or
    /// control).
    explicit LibcameraSource(LibcameraConfig config);
    /// Stops the camera. Every FrameRef taken from this source must have been
    /// released.
    ~LibcameraSource() override;
    LibcameraSource(const LibcameraSource&) = delete;
    LibcameraSource& operator=(const LibcameraSource&) = delete;

    const StreamInfo& info() const override;
    /// NotYet when no request completed within `timeout`; throws marq::Error
    /// once no frame came for frameTimeout.
    NextResult next(FrameRef& out, std::chrono::milliseconds timeout) override;
    /// An eventfd libcamera's thread counts up for every completed request.
    int waitFd() const override;
    std::string describe() const override;

    const LibcameraCounters& counters() const { return counters_; }
    /// The stream format libcamera delivers ("NV12", "BGR888"...).
    std::string nativeFormat() const;

    /// Ids of the cameras libcamera sees, for `marq record --list-cameras`
    /// style tools. Must not be called while a LibcameraSource exists (one
    /// camera manager per process).
    static std::vector<std::string> listCameras();

private:
    class Impl;
    std::unique_ptr<Impl> impl_;
    LibcameraCounters counters_;
};

}  // namespace marq::capture
