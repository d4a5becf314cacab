#pragma once
/// \file
/// Live capture from a V4L2 device (single- or multi-planar, mmap streaming,
/// buffers exported as dma-bufs). Frames are the driver's buffers: a FrameRef
/// holds one out of the driver and its last release queues it again.
///
/// When the consumer is slower than the camera, next() takes the newest
/// frame and gives older ones straight back to the driver (counted as
/// superseded); the driver always has buffers to fill. Frames the driver
/// itself lost (no buffer was queued in time) show as gaps in
/// v4l2_buffer.sequence, counted as driver drops; both carry on in
/// Frame::captureSequence, and the journal says how many were lost at most
/// once per dropLogInterval. When consumers hold every buffer, next() waits
/// for one to come back (counted as a buffer stall, logged at most once per
/// dropLogInterval); waitFd() is then the descriptor that says so. If the device disappears
/// (unplug, driver reset) the source is Lost (health()): next() logs it and
/// returns NotYet, later calls try to open the device again on a schedule
/// (at once, then 100 ms doubling up to maxBackoff; one non-blocking attempt
/// per call at most, waitFd() is a timerfd for the next one), and streaming
/// resumes on the same or a re-appeared device node without the process
/// restarting. A device that is there but sends nothing is logged every
/// frameTimeout (counted as a stall) and stays Streaming.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "marq/base/unique_fd.h"
#include "marq/capture/camera_config.h"
#include "marq/capture/frame_source.h"
#include "marq/capture/mode_selection.h"

namespace marq::capture {

/// The camera configuration as V4L2 reads it, and its reconnect timing.
struct V4l2Config : CameraConfig {
    std::chrono::milliseconds frameTimeout{2000};  ///< no frame for this long is a stall
    /// Longest wait between reconnect attempts; below a service watchdog's
    /// period, since attempts are what keeps it fed while the camera is away.
    std::chrono::milliseconds maxBackoff{5000};
    /// Drops are logged at most this often, with the count since the last line.
    std::chrono::milliseconds dropLogInterval{10000};
};

struct V4l2Counters {
    std::uint64_t frames = 0;             ///< delivered by next()
    std::uint64_t dropped = 0;            ///< dequeued but superseded by a newer frame
    std::uint64_t driverDropped = 0;      ///< never filled: gaps in v4l2_buffer.sequence
    std::uint64_t reconnects = 0;         ///< successful restarts after the device was lost
    std::uint64_t reconnectAttempts = 0;  ///< attempts to open a lost device, successful or not
    std::uint64_t stalls = 0;             ///< frameTimeout expiries
    std::uint64_t bufferStalls = 0;       ///< times every buffer was held by consumers
};

/// The V4L2 pixel formats (V4L2_PIX_FMT_*) that carry `format`, the
/// single-buffer layout first.
std::vector<std::uint32_t> v4l2FourccsFor(PixelFormat format);

struct V4l2FormatChoice {
    PixelFormat format = PixelFormat::Grey;
    std::uint32_t fourcc = 0;
    bool operator==(const V4l2FormatChoice&) const = default;
};

/// Format negotiation: the first of `wanted` (in order of preference) that
/// the device offers (`offered`: what VIDIOC_ENUM_FMT lists); nullopt when
/// it offers none of them.
std::optional<V4l2FormatChoice> chooseV4l2Format(std::span<const PixelFormat> wanted,
                                                 std::span<const std::uint32_t> offered);

class V4l2Source final : public FrameSource {
public:
    /// Opens and starts the device; throws marq::Error naming the device and
    /// what it lacks (not a capture device, no streaming, no usable format, a
    /// control it does not have).
    explicit V4l2Source(V4l2Config config);
    ~V4l2Source() override;
    V4l2Source(const V4l2Source&) = delete;
    V4l2Source& operator=(const V4l2Source&) = delete;

    const StreamInfo& info() const override;
    NextResult next(FrameRef& out, std::chrono::milliseconds timeout) override;
    /// The device node while streaming (BufferReturn's eventfd while
    /// consumers hold every buffer); a timerfd for the next reconnect
    /// attempt while Lost.
    int waitFd() const override;
    SourceHealth health() const override;
    /// dropped = superseded + driver drops; stalls = frame timeouts + buffer stalls.
    CaptureCounters captureCounters() const override;
    std::string describe() const override;

    const V4l2Counters& counters() const { return counters_; }

private:
    class Session;
    void deviceLost(int errnum, FrameRef& out);
    void scheduleAttempt(std::int64_t atNs);
    /// One attempt to open the lost device; true when it streams again.
    bool tryReconnect();
    void noteWaiting(std::int64_t nowNs);
    /// Counts the gap before a dequeued buffer's driver sequence number.
    void noteSequence(std::int64_t driverSequence);
    /// The journal's drop line, at most once per dropLogInterval.
    void noteDrops(std::int64_t nowNs);
    /// Every buffer is held: waits for one back; false when none came in time.
    bool waitForBuffer(std::int64_t deadlineNs);

    V4l2Config config_;
    StreamInfo info_;
    V4l2Counters counters_;
    std::int64_t firstTimestampNs_ = 0;
    std::int64_t lastFrameNs_ = 0;  ///< last frame (or stall report), monotonic
    /// Frame::captureSequence the next buffer should have; a session's
    /// driver numbers start from it (the outage of a reconnect is no drop).
    std::int64_t expectedSequence_ = 0;
    std::int64_t sessionBase_ = 0;
    std::int64_t lastDropLogNs_ = 0;
    std::uint64_t droppedAtLastLog_ = 0;
    bool starved_ = false;  ///< in a buffer stall (counted once)
    std::int64_t lastStallLogNs_ = 0;
    std::uint64_t stallsAtLastLog_ = 0;
    UniqueFd reconnectTimer_;  ///< fires when the next reconnect attempt is due
    std::int64_t nextAttemptNs_ = 0;
    std::chrono::milliseconds backoff_{100};
    std::uint64_t outageAttempts_ = 0;  ///< attempts since the device was lost
    std::unique_ptr<Session> session_;
    /// Sessions lost to an unplug whose buffers consumers still hold.
    std::vector<std::unique_ptr<Session>> retired_;
};

}  // namespace marq::capture
