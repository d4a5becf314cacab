#pragma once
/// \file
/// The main loop: one frame as thesis Figure 6.3 describes it — timings,
/// video, tracking, render (video background + 3D scene), 2D overlay,
/// present — in one place.

#include <functional>
#include <span>

#include "marq/app/stats.h"
#include "marq/capture/frame_source.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/frame_sink.h"
#include "marq/track/tracker.h"

namespace marq::app {

/// The tracker's view of a frame: its luminance plane read in place (no copy,
/// no allocation), whatever the pixel format.
track::LumaView lumaViewOf(const capture::Frame& frame);

/// Called after tracking with the frame and its detections (both valid for the call).
using FrameObserver = std::function<void(const capture::Frame&, std::span<const track::Detection>)>;

class FrameLoop {
public:
    /// All references are borrowed and must outlive the loop. `compositor`
    /// and `sink` may be null (tracking only; no output).
    FrameLoop(capture::FrameSource& source, track::Tracker& tracker, gfx::Compositor* compositor,
              gfx::FrameSink* sink, RunStats& stats);

    void setObserver(FrameObserver observer) { observer_ = std::move(observer); }

    /// Runs one frame; false at the end of the stream.
    bool runFrame();

private:
    capture::FrameSource& source_;
    track::Tracker& tracker_;
    gfx::Compositor* compositor_;
    gfx::FrameSink* sink_;
    RunStats& stats_;
    FrameObserver observer_;
    capture::FrameRef frame_;
};

}  // namespace marq::app
