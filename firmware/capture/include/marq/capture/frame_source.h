#pragma once
/// \file
/// The capture room's one interface: something that delivers frames in order.
/// Backends (recorded video now; V4L2 and libcamera later) live in one folder
/// each and are created by name.

#include <memory>
#include <string>

#include "marq/capture/frame.h"
#include "marq/capture/frame_pool.h"

namespace marq::capture {

struct StreamInfo {
    int width = 0;
    int height = 0;
    PixelFormat format = PixelFormat::Grey;
    int fpsNumerator = 0;  ///< nominal frame rate; 0/0 when unknown
    int fpsDenominator = 0;
    std::int64_t frameCount = -1;  ///< -1 for live sources
};

enum class Pacing {
    AsFastAsPossible,  ///< deliver the next frame immediately
    RealTime,          ///< wait until the frame's timestamp (from the first next())
};

class FrameSource {
public:
    virtual ~FrameSource() = default;

    virtual const StreamInfo& info() const = 0;

    /// Replaces `frame` with a reference to the next frame and returns true,
    /// (a live source may release `frame` early while it recovers a device),
    /// or returns false at the end of the stream (`frame` is then unchanged).
    /// The buffer goes back to the source when the last copy of the reference
    /// is released. Throws marq::Error on malformed input (naming the frame
    /// and byte). Must not allocate or copy pixels.
    virtual bool next(FrameRef& frame) = 0;

    /// A short human description ("y4m:/path/file.y4m").
    virtual std::string describe() const = 0;
};

}  // namespace marq::capture
