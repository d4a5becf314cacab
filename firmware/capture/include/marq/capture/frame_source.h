#pragma once
/// \file
/// The capture room's one interface: something that delivers frames in order.
/// Backends (recorded video, V4L2, libcamera, the turning pass) live in one
/// folder each.

#include <chrono>
#include <cstdint>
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

/// What one FrameSource::next() call gave.
enum class NextResult {
    Frame,   ///< `frame` now holds the next frame
    NotYet,  ///< no frame within the timeout; call again (a live source may be reconnecting)
    Ended,   ///< the end of the stream: every later call says so too
};

/// What a source does between frames; a file is always Streaming.
enum class SourceState {
    Streaming,  ///< frames arrive (or will, when their time comes)
    Lost,       ///< the device went away; the source tries to open it again
};

struct SourceHealth {
    SourceState state = SourceState::Streaming;
    /// Attempts to open a lost device so far (successful ones included).
    /// They are the loop's progress while no frame can come: marqd feeds its
    /// watchdog on each, not on the clock.
    std::uint64_t reconnectAttempts = 0;
};

/// What a live source lost on the way to its consumer; all zero for files.
struct CaptureCounters {
    std::uint64_t frames = 0;   ///< delivered by next()
    std::uint64_t dropped = 0;  ///< never delivered: the gaps in Frame::captureSequence
    /// Waits that had nothing to wait for: no frame for the source's frame
    /// timeout, or every buffer held by consumers.
    std::uint64_t stalls = 0;
};

/// Contracts every source keeps:
/// - next() never waits longer than its timeout (a few ms of work past it at
///   most, e.g. one reconnect attempt); a timeout of zero only looks.
/// - It never blocks on anything but its own descriptor (waitFd()) or, for
///   a paced file, the clock: a device that went away is a state of the
///   source (health()), retried on a schedule by later calls, not a call
///   that blocks until it is back.
/// - Thread: one consumer thread calls next(); FrameRefs may be released on
///   any thread.
class FrameSource {
public:
    /// Wait without limit (a finite source's next() returns Frame or Ended).
    static constexpr std::chrono::milliseconds kForever{-1};

    virtual ~FrameSource() = default;

    virtual const StreamInfo& info() const = 0;

    /// Waits up to `timeout` (kForever: no limit) for the next frame.
    /// Frame: `frame` is replaced with a reference to it. NotYet: nothing
    /// within the timeout; `frame` is unchanged, except that a live source
    /// releases it when its device is lost (so the old device node can
    /// close before the driver comes back). Ended: the end of the stream,
    /// `frame` unchanged. The buffer goes back to the source when the last
    /// copy of the reference is released. Throws marq::Error on malformed
    /// input (naming the frame and byte). Must not allocate or copy pixels.
    virtual NextResult next(FrameRef& frame, std::chrono::milliseconds timeout) = 0;

    /// A descriptor that becomes readable when next() has something to do
    /// (a filled camera buffer, a reconnect attempt due, a paced frame's
    /// time); -1 when next(frame, 0) is always worth calling (a file read
    /// as fast as possible). It may change after any next() call (a new
    /// device node after a reconnect): ask again before each wait. Owned by
    /// the source.
    virtual int waitFd() const { return -1; }

    virtual SourceHealth health() const { return {}; }

    /// Totals since the source was opened; read on the consumer thread.
    virtual CaptureCounters captureCounters() const { return {}; }

    /// A short human description ("y4m:/path/file.y4m").
    virtual std::string describe() const = 0;
};

/// Waits without limit for the next frame: true with one, false at the end.
/// For tools and tests that read a stream to its end; a daemon's loop calls
/// next() with a timeout instead.
bool nextFrame(FrameSource& source, FrameRef& frame);

}  // namespace marq::capture
