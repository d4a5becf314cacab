#include "marq/app/frame_loop.h"

#include <algorithm>
#include <array>
#include <string>

#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "marq/base/log.h"

namespace marq::app {

track::LumaView lumaViewOf(const capture::Frame& frame) {
    if (capture::isPackedRgb(frame.format)) {
        throw Error("frame " + std::to_string(frame.sequence) + " is " +
                    std::string(capture::pixelFormatName(frame.format)) +
                    ", which has no luminance plane (convert it with app::FrameLuma)");
    }
    track::LumaView view{frame.luma().data, frame.width, frame.height, frame.luma().stride,
                         frame.luma().pixelStep};
    view.timestampNs = frame.timestampNs;
    return view;
}

const capture::Frame& FrameLuma::luminanceOf(const capture::Frame& frame) {
    if (!capture::isPackedRgb(frame.format)) return frame;
    track::PackedRgb packed = track::PackedRgb::Rgb24;
    if (frame.format == capture::PixelFormat::Bgr24) packed = track::PackedRgb::Bgr24;
    if (frame.format == capture::PixelFormat::Rgb565) packed = track::PackedRgb::Rgb565;
    const capture::Plane& pixels = frame.planes[0];
    const track::LumaView luma =
        converter_.convert({pixels.data, frame.width, frame.height, pixels.stride, packed});
    grey_.sequence = frame.sequence;
    grey_.captureSequence = frame.captureSequence;
    grey_.timestampNs = frame.timestampNs;
    grey_.dequeuedNs = frame.dequeuedNs;
    grey_.width = frame.width;
    grey_.height = frame.height;
    grey_.format = capture::PixelFormat::Grey;
    grey_.planes = {};
    grey_.planes[0] = capture::Plane{luma.pixels, luma.stride, 1, -1, 0};
    grey_.planeCount = 1;
    ++converted_;
    return grey_;
}

FrameLoop::FrameLoop(capture::FrameSource& source, track::Tracker& tracker,
                     gfx::Compositor* compositor, gfx::FrameSink* sink, RunStats& stats)
    : source_(source), tracker_(tracker), compositor_(compositor), sink_(sink), stats_(stats) {
    sceneTexts_.reserve(64);
    inputs_.reserve(256);
}

bool FrameLoop::runFrame() {
    for (;;) {
        switch (step(capture::FrameSource::kForever)) {
            case capture::NextResult::Frame: return true;
            case capture::NextResult::Ended: return false;
            case capture::NextResult::NotYet: break;  // a live source reconnecting
        }
    }
}

capture::NextResult FrameLoop::step(std::chrono::milliseconds timeout) {
    // Retrieve video: the frame starts when it is there.
    const std::int64_t frameStart = monotonicNs();
    const capture::NextResult got = source_.next(frame_, timeout);
    if (got != capture::NextResult::Frame) return got;
    std::int64_t t = monotonicNs();
    const std::int64_t videoNs = t - frameStart;
    stats_.recordStage(Stage::Video, videoNs);

    // Application update: this frame's keys and taps move the UI's focus,
    // turn its ring and fire its buttons before anything is drawn.
    if (input_ != nullptr && ui_ != nullptr) {
        inputs_.clear();
        input_->take(inputs_);
        if (!inputs_.empty()) {
            const std::span<const gfx::ui::UiEvent> events = ui_->handleInput(inputs_);
            if (!events.empty() && uiEvents_) uiEvents_(events);
        }
    }

    // Network requests: sent now, answered while tracking and drawing run.
    std::int64_t networkNs = 0;
    if (network_ != nullptr) {
        const std::int64_t sendStart = monotonicNs();
        network_->sendRequests();
        networkNs = monotonicNs() - sendStart;
    }

    // Update tracking.
    t = monotonicNs();
    if (frame_->dequeuedNs > 0) stats_.recordStage(Stage::CaptureLatency, t - frame_->dequeuedNs);
    // Packed RGB pays its one table pass here; every other format is read in place.
    const capture::Frame& luminance = luma_.luminanceOf(*frame_);
    const std::span<const track::Detection> detections = tracker_.detect(lumaViewOf(luminance));
    std::int64_t now = monotonicNs();
    const std::int64_t trackingNs = now - t;
    stats_.recordStage(Stage::Tracking, trackingNs);
    t = now;
    if (observer_) observer_(*frame_, detections);

    if (compositor_ != nullptr) {
        // Render: video background (in colour, from the frame as captured;
        // the luminance above is the tracker's), then the 3D scene.
        // The frame as captured, with its owner: a display that scans the
        // capture buffer out holds it until it no longer reads it.
        compositor_->drawVideo(*frame_, frame_);
        if (scene_ != nullptr) {
            // Stream time, not wall time: a replay animates the same way at
            // any speed.
            scene_->update({detections, static_cast<double>(frame_->timestampNs) * 1e-9});
            scene_->render(sceneList_, ui_ != nullptr ? &sceneTexts_ : nullptr);
            compositor_->drawMeshes(sceneList_);
        } else if (markerCubes_ != nullptr) {
            markerCubes_->build(detections, markerList_);
            compositor_->drawMeshes(markerList_);
        }
        now = monotonicNs();
        const std::int64_t renderNs = now - t;
        stats_.recordStage(Stage::Render, renderNs);
        t = now;

        // 2D overlay on top of the scene, then the widgets (thesis: render
        // 2D widgets, debug information).
        overlay_.reset(frame_->width, frame_->height);
        gfx::drawMarkerOverlay(overlay_, detections);
        compositor_->drawRects(overlay_);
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
        network_->noteCapture(source_.captureCounters());
        network_->receiveReplies(frame_->sequence, detections);
        lastNetworkNs_ = networkNs + monotonicNs() - receiveStart;
        stats_.recordStage(Stage::Network, lastNetworkNs_);
    }
    lastFrameNs_ = monotonicNs() - frameStart;
    stats_.recordStage(Stage::Frame, lastFrameNs_);
    stats_.recordFrame(static_cast<int>(detections.size()));
    return capture::NextResult::Frame;
}

gfx::FramebufferView FrameLoop::showCameraLost() {
    if (compositor_ == nullptr) return {};
    const capture::StreamInfo& info = source_.info();
    if (lostPixels_.empty()) {
        // Dark grey, so a display that shows it is told from one that is off.
        lostPixels_.assign(static_cast<std::size_t>(info.width) * info.height, 32);
        lostFrame_.width = info.width;
        lostFrame_.height = info.height;
        lostFrame_.format = capture::PixelFormat::Grey;
        lostFrame_.planes[0] = capture::Plane{lostPixels_.data(), info.width, 1, -1, 0};
        lostFrame_.planeCount = 1;
    }
    if (!lostScreenTried_) {
        lostScreenTried_ = true;
        try {
            gfx::ui::ScreenOptions options;
            options.width = info.width;
            options.height = info.height;
            lostScreen_ = std::make_unique<gfx::ui::Screen>(options);
            const gfx::scene::SceneText text{
                "camera lost",
                {static_cast<float>(info.width) / 2, static_cast<float>(info.height) / 2},
                1.0F,
                static_cast<float>(std::max(info.height / 10, 12)),
                0xFFFFFFFFU};
            lostScreen_->setSceneTexts({&text, 1});
        } catch (const Error& e) {
            MARQ_LOG(Warning) << "camera lost: a plain picture without its text (" << e.what()
                              << ")";
            lostScreen_.reset();
        }
    }
    lostFrame_.dequeuedNs = monotonicNs();
    compositor_->drawVideo(lostFrame_);
    if (lostScreen_) compositor_->drawLayer(lostScreen_->draw());
    const gfx::FramebufferView picture = compositor_->finish();
    if (sink_ != nullptr) sink_->write(picture);
    return picture;
}

}  // namespace marq::app
