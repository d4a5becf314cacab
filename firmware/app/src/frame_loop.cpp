#include "marq/app/frame_loop.h"

#include "marq/base/clock.h"

namespace marq::app {

track::LumaView lumaViewOf(const capture::Frame& frame) {
    return {frame.luma().data, frame.width, frame.height, frame.luma().stride,
            frame.luma().pixelStep};
}

FrameLoop::FrameLoop(capture::FrameSource& source, track::Tracker& tracker,
                     gfx::Compositor* compositor, gfx::FrameSink* sink, RunStats& stats)
    : source_(source), tracker_(tracker), compositor_(compositor), sink_(sink), stats_(stats) {}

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
    stats_.recordStage(Stage::Video, t - videoStart);

    // Update tracking.
    if (frame_->dequeuedNs > 0) stats_.recordStage(Stage::CaptureLatency, t - frame_->dequeuedNs);
    const std::span<const track::Detection> detections = tracker_.detect(lumaViewOf(*frame_));
    std::int64_t now = monotonicNs();
    stats_.recordStage(Stage::Tracking, now - t);
    t = now;
    if (observer_) observer_(*frame_, detections);

    if (compositor_ != nullptr) {
        // Render: video background, then the 3D scene.
        compositor_->drawVideo(*frame_);
        if (scene_ != nullptr) {
            // Stream time, not wall time: a replay animates the same way at
            // any speed.
            scene_->update({detections, static_cast<double>(frame_->timestampNs) * 1e-9});
            scene_->render(sceneList_);
            compositor_->drawMeshes(sceneList_);
        } else {
            compositor_->drawScene(detections);
        }
        now = monotonicNs();
        stats_.recordStage(Stage::Render, now - t);
        t = now;

        // 2D overlay on top of the scene.
        compositor_->drawOverlay(detections);
        now = monotonicNs();
        stats_.recordStage(Stage::Overlay, now - t);
        t = now;

        // Finish frame: present the picture.
        const gfx::FramebufferView picture = compositor_->finish();
        if (sink_ != nullptr) sink_->write(picture);
        now = monotonicNs();
        stats_.recordStage(Stage::Present, now - t);
    }
    // Network replies: whatever arrived during the frame.
    if (network_ != nullptr) {
        const std::int64_t receiveStart = monotonicNs();
        network_->receiveReplies(frame_->sequence, detections);
        stats_.recordStage(Stage::Network, networkNs + monotonicNs() - receiveStart);
    }
    stats_.recordStage(Stage::Frame, monotonicNs() - frameStart);
    stats_.recordFrame(static_cast<int>(detections.size()));
    return true;
}

}  // namespace marq::app
