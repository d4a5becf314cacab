#pragma once
/// \file
/// The main loop: one frame as thesis Figure 6.3 describes it — timings,
/// video, tracking, render (video background + 3D scene), 2D overlay,
/// present — in one place.

#include <cstdint>
#include <functional>
#include <span>

#include "marq/app/stats.h"
#include "marq/capture/frame_source.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/frame_sink.h"
#include "marq/gfx/scene_graph.h"
#include "marq/gfx/ui.h"
#include "marq/track/tracker.h"

namespace marq::app {

/// The tracker's view of a frame: its luminance plane read in place (no copy,
/// no allocation), whatever the pixel format.
track::LumaView lumaViewOf(const capture::Frame& frame);

/// Called after tracking with the frame and its detections (both valid for the call).
using FrameObserver = std::function<void(const capture::Frame&, std::span<const track::Detection>)>;

/// The shared state's part of a frame (thesis chapter 5, figure 5.7): the
/// frame's requests go out before video and tracking, and the replies are
/// taken after the picture is presented, so the network round trip overlaps
/// the frame's work instead of adding to it. Neither call may block.
class FrameNetwork {
public:
    virtual ~FrameNetwork() = default;
    /// Early: sends what the previous frames decided.
    virtual void sendRequests() = 0;
    /// Late: takes replies and notices; `detections` are this frame's.
    virtual void receiveReplies(std::uint64_t sequence,
                                std::span<const track::Detection> detections) = 0;
};

class FrameLoop {
public:
    /// All references are borrowed and must outlive the loop. `compositor`
    /// and `sink` may be null (tracking only; no output).
    FrameLoop(capture::FrameSource& source, track::Tracker& tracker, gfx::Compositor* compositor,
              gfx::FrameSink* sink, RunStats& stats);

    void setObserver(FrameObserver observer) { observer_ = std::move(observer); }
    /// Borrowed; null: no shared state.
    void setNetwork(FrameNetwork* network) { network_ = network; }
    /// Borrowed; drawn instead of the marker cubes, animated by the frames'
    /// timestamps. Null: the cubes.
    void setScene(gfx::scene::Scene* scene) { scene_ = scene; }
    /// Borrowed; the 2D widget layer drawn after the overlay (its marker
    /// frames follow the detections, the scene's Text nodes are drawn on it,
    /// the profiling overlay gets the stage timings). Null: none.
    void setUi(gfx::ui::Screen* ui) { ui_ = ui; }

    /// Runs one frame; false at the end of the stream.
    bool runFrame();

private:
    capture::FrameSource& source_;
    track::Tracker& tracker_;
    gfx::Compositor* compositor_;
    gfx::FrameSink* sink_;
    RunStats& stats_;
    FrameObserver observer_;
    FrameNetwork* network_ = nullptr;
    gfx::scene::Scene* scene_ = nullptr;
    gfx::DrawList sceneList_;  ///< reused: grows to the scene's size once
    gfx::ui::Screen* ui_ = nullptr;
    std::vector<gfx::scene::SceneText> sceneTexts_;  ///< reserved once
    /// The previous frame's overlay, present, network and whole-frame
    /// times: what the profiling overlay shows for the stages after it.
    std::int64_t lastOverlayNs_ = 0, lastPresentNs_ = 0, lastNetworkNs_ = 0, lastFrameNs_ = 0;
    capture::FrameRef frame_;
};

}  // namespace marq::app
