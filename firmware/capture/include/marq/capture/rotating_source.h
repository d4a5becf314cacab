#pragma once
/// \file
/// Quarter turns for cameras whose driver cannot rotate.
///
/// Sensors are often mounted sideways, and a driver that reports the wrong
/// orientation is common; V4L2 and libcamera can flip (and so turn by 180°)
/// but rarely turn by 90°. RotatingSource wraps any FrameSource and turns its
/// frames by 90, 180 or 270 degrees clockwise into buffers of its own, so
/// that everything downstream (tracker, compositor, recorder) sees an upright
/// picture and needs no notion of orientation.
///
/// This is the one place in the capture path that copies pixels, and it does
/// so only when configured: each frame is turned once (luminance and
/// chrominance, a tiled pass that `marq bench capture` measures) and the
/// source's buffer is released at once. Buffers are allocated when the
/// source is made, never per frame. Output is Grey for Grey input, I420
/// (Yuv420) for the YUV formats (a YUYV picture's 4:2:2 chrominance becomes
/// 4:2:0 on the way) and the same packed RGB format for packed RGB input.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "marq/capture/frame_source.h"

namespace marq::capture {

/// Clockwise turn of `degrees` (0, 90, 180 or 270); throws marq::Error
/// naming the value otherwise.
int checkedQuarterTurn(int degrees);

class RotatingSource final : public FrameSource {
public:
    /// Turns `inner`'s frames by `degrees` clockwise (90, 180 or 270) into
    /// `buffers` buffers (at least 2: one the consumer holds, one being
    /// filled). Throws marq::Error for another angle or a YUV picture of
    /// odd width or height.
    RotatingSource(std::unique_ptr<FrameSource> inner, int degrees, std::size_t buffers = 4);
    ~RotatingSource() override;
    RotatingSource(const RotatingSource&) = delete;
    RotatingSource& operator=(const RotatingSource&) = delete;

    const StreamInfo& info() const override { return info_; }
    /// Takes the inner source's next frame (within `timeout`), releases
    /// `frame`, turns the inner frame into a free buffer and releases the
    /// inner frame. NotYet and Ended are the inner source's (a lost camera
    /// releases `frame` as the camera would). Throws marq::Error when every
    /// buffer is still held by consumers (they keep more frames than they
    /// said they would).
    NextResult next(FrameRef& frame, std::chrono::milliseconds timeout) override;
    /// The inner source's.
    int waitFd() const override { return inner_->waitFd(); }
    SourceHealth health() const override { return inner_->health(); }
    CaptureCounters captureCounters() const override { return inner_->captureCounters(); }
    std::string describe() const override;

    int degrees() const { return degrees_; }

private:
    std::unique_ptr<FrameSource> inner_;
    int degrees_;
    StreamInfo info_;
    std::vector<std::vector<std::uint8_t>> storage_;
    FramePool pool_;
    FrameRef innerFrame_;
};

}  // namespace marq::capture
