#include "marq/app/frame_loop.h"

#include <array>

#include "marq/base/clock.h"

namespace marq::app {

track::LumaView lumaViewOf(const capture::Frame& frame) {
    return {frame.luma().data, frame.width, frame.height, frame.luma().stride,
            frame.luma().pixelStep};
}

FrameLoop::FrameLoop(capture::FrameSource& source, track::Tracker& tracker,
                     gfx::Compositor* compositor, gfx::FrameSink* sink, RunStats& stats)
    : source_(source), tracker_(tracker), compositor_(compositor), sink_(sink), stats_(stats) {
    sceneTexts_.reserve(64);
}

bool FrameLoop::runFrame() {
    // Update profiler and timings: one time base for the whole frame.
    const std::int64_t frameStart = monotonicNs();

    // Application update belongs here once it exists.

    // Network requests: sent now, answered while video and tracking run.
    std::int64_t networkNs = 0;
    if (network_ != nullptr) {
        network_->sendRequests();
        networkNs = monotonicNs() - frameStart;
    }

    // Retrieve video.
    const std::int64_t videoStart = monotonicNs();
    if (!source_.next(frame_)) return false;
    std::int64_t t = monotonicNs();
    const std::int64_t videoNs = t - videoStart;
    stats_.recordStage(Stage::Video, videoNs);

    // Update tracking.
    if (frame_->dequeuedNs > 0) stats_.recordStage(Stage::CaptureLatency, t - frame_->dequeuedNs);
    const std::span<const track::Detection> detections = tracker_.detect(lumaViewOf(*frame_));
    std::int64_t now = monotonicNs();
    const std::int64_t trackingNs = now - t;
    stats_.recordStage(Stage::Tracking, trackingNs);
    t = now;
    if (observer_) observer_(*frame_, detections);

    if (compositor_ != nullptr) {
        // Render: video background, then the 3D scene.
        compositor_->drawVideo(*frame_);
        if (scene_ != nullptr) {
            // Stream time, not wall time: a replay animates the same way at
            // any speed.
            scene_->update({detections, static_cast<double>(frame_->timestampNs) * 1e-9});
            scene_->render(sceneList_, ui_ != nullptr ? &sceneTexts_ : nullptr);
            compositor_->drawMeshes(sceneList_);
        } else {
            compositor_->drawScene(detections);
        }
        now = monotonicNs();
        const std::int64_t renderNs = now - t;
        stats_.recordStage(Stage::Render, renderNs);
        t = now;

        // 2D overlay on top of the scene, then the widgets (thesis: render
        // 2D widgets, debug information).
        compositor_->drawOverlay(detections);
        if (ui_ != nullptr) {
            // This frame's stages so far, the previous frame's for the rest.
            const std::array<gfx::ui::StageTime, 7> stages{
                gfx::ui::StageTime{"video", videoNs},
                gfx::ui::StageTime{"tracking", trackingNs},
                gfx::ui::StageTime{"render", renderNs},
                gfx::ui::StageTime{"overlay", lastOverlayNs_},
                gfx::ui::StageTime{"present", lastPresentNs_},
                gfx::ui::StageTime{"frame", lastFrameNs_},
                gfx::ui::StageTime{"network", lastNetworkNs_}};
            const std::span<const gfx::ui::StageTime> all(stages);
            ui_->addProfile(frameStart, network_ != nullptr ? all : all.first(6));
            ui_->update(detections);
            if (scene_ != nullptr) ui_->setSceneTexts(sceneTexts_);
            compositor_->drawLayer(ui_->draw());
        }
        now = monotonicNs();
        stats_.recordStage(Stage::Overlay, now - t);
        lastOverlayNs_ = now - t;
        t = now;

        // Finish frame: present the picture.
        const gfx::FramebufferView picture = compositor_->finish();
        if (sink_ != nullptr) sink_->write(picture);
        now = monotonicNs();
        stats_.recordStage(Stage::Present, now - t);
        lastPresentNs_ = now - t;
    }
    // Network replies: whatever arrived during the frame.
    if (network_ != nullptr) {
        const std::int64_t receiveStart = monotonicNs();
        network_->receiveReplies(frame_->sequence, detections);
        lastNetworkNs_ = networkNs + monotonicNs() - receiveStart;
        stats_.recordStage(Stage::Network, lastNetworkNs_);
    }
    lastFrameNs_ = monotonicNs() - frameStart;
    stats_.recordStage(Stage::Frame, lastFrameNs_);
    stats_.recordFrame(static_cast<int>(detections.size()));
    return true;
}

}  // namespace marq::app
