#pragma once
/// \file
/// The main loop: one frame as thesis Figure 6.3 describes it — timings,
/// video, tracking, render (video background + 3D scene), 2D overlay,
/// present — in one place.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "marq/app/stats.h"
#include "marq/app/ui_input.h"
#include "marq/capture/frame_source.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/frame_sink.h"
#include "marq/gfx/marker_content.h"
#include "marq/gfx/scene_graph.h"
#include "marq/gfx/ui.h"
#include "marq/track/luma_convert.h"
#include "marq/track/tracker.h"

namespace marq::app {

/// The tracker's view of a frame whose luminance plane can be read in place
/// (GREY, NV12, YUV420, YUYV: no copy, no allocation). Throws marq::Error for
/// packed RGB, which has no luminance plane: use FrameLuma.
track::LumaView lumaViewOf(const capture::Frame& frame);

/// The capture-to-track boundary for a stream of frames in any pixel format.
/// GREY, NV12, YUV420 and YUYV frames pass through untouched (their
/// luminance is read in place); packed RGB frames (RGB24, BGR24, RGB565)
/// are converted by track::LumaConverter (exact BT.601, one table pass)
/// into one plane that is allocated for the first frame and reused for
/// every later one: nothing is allocated per frame.
class FrameLuma {
public:
    /// `frame` itself when its luminance is read in place; for packed RGB a
    /// Grey frame (same sequence, timestamps and size) over the converted
    /// plane, valid until the next call. The compositor draws the original
    /// frame, in colour.
    const capture::Frame& luminanceOf(const capture::Frame& frame);
    /// The tracker's view of luminanceOf(frame).
    track::LumaView view(const capture::Frame& frame) { return lumaViewOf(luminanceOf(frame)); }
    /// Frames converted from packed RGB so far.
    std::uint64_t converted() const { return converted_; }

private:
    track::LumaConverter converter_;
    capture::Frame grey_;
    std::uint64_t converted_ = 0;
};

/// Called after tracking with the frame and its detections (both valid for the call).
using FrameObserver = std::function<void(const capture::Frame&, std::span<const track::Detection>)>;

using UiEventObserver = std::function<void(std::span<const gfx::ui::UiEvent>)>;

/// The shared state's part of a frame (thesis chapter 5, figure 5.7): the
/// frame's requests go out before tracking, and the replies are taken after
/// the picture is presented, so the network round trip overlaps the frame's
/// work instead of adding to it. No call may block.
class FrameNetwork {
public:
    virtual ~FrameNetwork() = default;
    /// Early: sends what the previous frames decided.
    virtual void sendRequests() = 0;
    /// Late: takes replies and notices; `detections` are this frame's.
    virtual void receiveReplies(std::uint64_t sequence,
                                std::span<const track::Detection> detections) = 0;
    /// Before receiveReplies: what the source lost so far, for the telemetry.
    virtual void noteCapture(const capture::CaptureCounters& counters) { (void)counters; }
    /// On the loop's timer when no frame came since its last tick (the
    /// camera is away or slow): takes replies and keeps the telemetry
    /// going, with what the source does.
    virtual void idle(capture::SourceState source) = 0;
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
    /// Borrowed; the cubes on the posed markers, built into a draw list
    /// each frame there is no scene. Null: no cubes (the 2D overlay is
    /// drawn either way).
    void setMarkerCubes(const gfx::MarkerScene* cubes) { markerCubes_ = cubes; }
    /// Borrowed; the 2D widget layer drawn after the overlay (its marker
    /// frames follow the detections, the scene's Text nodes are drawn on it,
    /// the profiling overlay gets the stage timings). Null: none.
    void setUi(gfx::ui::Screen* ui) { ui_ = ui; }
    /// Borrowed; keys and taps, read at the frame's application update and
    /// handed to the UI (focus, ring, buttons). Null: no input.
    void setInput(UiInputSource* input) { input_ = input; }
    /// Called with what the player did in a frame (button actions, ring
    /// picks, closed dialogs), when there was something; the events are
    /// valid for the call.
    void setUiEventObserver(UiEventObserver observer) { uiEvents_ = std::move(observer); }

    /// Waits up to `timeout` for the source's next frame (capture::FrameSource
    /// contracts) and, when one came, runs it through the pipeline.
    capture::NextResult step(std::chrono::milliseconds timeout);
    /// Waits without limit for the next frame and runs it; false at the end
    /// of the stream. For tools and tests that run a stream to its end.
    bool runFrame();
    /// While the camera is lost: a plain dark picture with "camera lost" on
    /// it, presented like a frame (nothing without a compositor). The text
    /// needs the UI font (kDefaultFont); without it the picture stays plain
    /// and a warning says why, once. Returns the picture (valid until the
    /// next frame is drawn; empty without a compositor).
    gfx::FramebufferView showCameraLost();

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
    const gfx::MarkerScene* markerCubes_ = nullptr;
    gfx::DrawList markerList_;  ///< reused: the cubes' capacity, reserved by the first build
    gfx::RectList overlay_;     ///< reused: the marker overlay's rectangles
    gfx::ui::Screen* ui_ = nullptr;
    UiInputSource* input_ = nullptr;
    std::vector<gfx::ui::UiInput> inputs_;  ///< reserved once
    UiEventObserver uiEvents_;
    std::vector<gfx::scene::SceneText> sceneTexts_;  ///< reserved once
    /// The previous frame's overlay, present, network and whole-frame
    /// times: what the profiling overlay shows for the stages after it.
    std::int64_t lastOverlayNs_ = 0, lastPresentNs_ = 0, lastNetworkNs_ = 0, lastFrameNs_ = 0;
    capture::FrameRef frame_;
    FrameLuma luma_;
    /// showCameraLost()'s picture and its text layer, made on first use.
    std::vector<std::uint8_t> lostPixels_;
    capture::Frame lostFrame_;
    std::unique_ptr<gfx::ui::Screen> lostScreen_;
    bool lostScreenTried_ =
        false;  ///< packed RGB frames' luminance, converted into one reused plane
};

}  // namespace marq::app
