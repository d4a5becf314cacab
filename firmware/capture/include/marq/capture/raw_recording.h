#pragma once
/// \file
/// Raw recordings: a camera session stored as the exact bytes the pipeline
/// saw, so it replays bit-exactly (any pixel format, unlike Y4M).
///
/// FILE.raw holds the frames back to back, each the planes with tight strides
/// (grey: Y; yuv420: Y, Cb, Cr; nv12: Y, CbCr; yuyv, rgb24, bgr24, rgb565:
/// the packed rows).
/// FILE.raw.idx is text: a header line
///   marq-raw 1 WIDTH HEIGHT FORMAT FPS_NUM FPS_DEN FRAME_BYTES
/// then one line per frame: "SEQUENCE TIMESTAMP_NS". A recording cut short
/// by a crash or power loss keeps every frame whose index line is complete.

#include <cstdint>
#include <filesystem>
#include <memory>

#include "marq/capture/frame_source.h"

namespace marq::capture {

/// Bytes of one frame of this size and format in a raw recording.
std::size_t rawFrameBytes(int width, int height, PixelFormat format);

class RawRecorder {
public:
    /// Throws marq::Error if the files cannot be created.
    RawRecorder(const std::filesystem::path& file, const StreamInfo& info);
    ~RawRecorder();
    RawRecorder(const RawRecorder&) = delete;
    RawRecorder& operator=(const RawRecorder&) = delete;

    /// Appends one frame (its planes, honouring their strides); the index line
    /// is written after the pixels, so an index never names a torn frame.
    void write(const Frame& frame);
    /// Flushes both files to disk and closes them; throws on failure.
    void close();
    std::uint64_t framesWritten() const { return frames_; }

private:
    struct Files;
    std::unique_ptr<Files> files_;
    StreamInfo info_;
    std::uint64_t frames_ = 0;
};

/// Replays a raw recording: frames point into the mapped file; RealTime
/// pacing follows the recorded timestamps.
class RawSource final : public FrameSource {
public:
    /// Throws marq::Error ("FILE.idx:LINE: ...") on a malformed index or a
    /// data file shorter than the index says.
    explicit RawSource(const std::filesystem::path& file, Pacing pacing = Pacing::AsFastAsPossible,
                       bool loop = false);
    ~RawSource() override;
    RawSource(const RawSource&) = delete;
    RawSource& operator=(const RawSource&) = delete;

    const StreamInfo& info() const override;
    NextResult next(FrameRef& out, std::chrono::milliseconds timeout) override;
    /// With real-time pacing a timerfd for the next frame's time; -1 otherwise.
    int waitFd() const override;
    std::string describe() const override;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace marq::capture
