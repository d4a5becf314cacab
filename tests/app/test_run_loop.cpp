// The daemon's loop owns its clock: the watchdog is fed by progress (a
// frame, or a lost camera's reconnect attempt), never by the timer alone;
// telemetry and the "camera lost" picture go on while no frame comes.

#include <gtest/gtest.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "marq/app/frame_loop.h"
#include "marq/app/pipeline.h"
#include "marq/app/run.h"
#include "marq/base/event_loop.h"
#include "marq/base/unique_fd.h"
#include "marq/capture/frame_pool.h"
#include "marq/gfx/compositor.h"
#include "support/ground_truth.h"

namespace {

using namespace std::chrono_literals;
using marq::capture::NextResult;
using marq::capture::SourceState;

// A live source the test drives: each write to its eventfd is one event,
// either a frame or (while lost) one reconnect attempt.
class ScriptedCamera final : public marq::capture::FrameSource {
public:
    ScriptedCamera() : pool_(4, {}), pixels_(64 * 48, 128), event_(::eventfd(0, EFD_NONBLOCK)) {
        info_.width = 64;
        info_.height = 48;
    }
    const marq::capture::StreamInfo& info() const override { return info_; }
    std::string describe() const override { return "test:scripted"; }
    int waitFd() const override { return event_.get(); }
    marq::capture::SourceHealth health() const override {
        return {lost_ ? SourceState::Lost : SourceState::Streaming, attempts_};
    }
    NextResult next(marq::capture::FrameRef& out, std::chrono::milliseconds) override {
        std::uint64_t events = 0;
        if (::read(event_.get(), &events, sizeof events) != sizeof events)
            return NextResult::NotYet;
        if (lost_) {
            attempts_ += 1;
            return NextResult::NotYet;
        }
        const std::size_t slot = pool_.findFree();
        marq::capture::Frame& frame = pool_.frameOf(slot);
        frame.width = 64;
        frame.height = 48;
        frame.planeCount = 1;
        frame.planes[0] = {pixels_.data(), 64};
        frame.sequence = frames_++;
        out = pool_.publish(slot);
        return NextResult::Frame;
    }

    void post() const {
        const std::uint64_t one = 1;
        ASSERT_EQ(::write(event_.get(), &one, sizeof one), 8);
    }
    void setLost(bool lost) { lost_ = lost; }

private:
    marq::capture::StreamInfo info_;
    marq::capture::FramePool pool_;
    std::vector<std::uint8_t> pixels_;
    marq::UniqueFd event_;
    std::atomic<bool> lost_{false};
    std::uint64_t attempts_ = 0;
    std::uint64_t frames_ = 0;
};

class CountingNetwork final : public marq::app::FrameNetwork {
public:
    void sendRequests() override {}
    void receiveReplies(std::uint64_t, std::span<const marq::track::Detection>) override {
        ++frames;
    }
    void idle(SourceState source) override {
        ++idles;
        if (source == SourceState::Lost) ++lostIdles;
    }
    int frames = 0, idles = 0, lostIdles = 0;
};

struct Harness {
    ScriptedCamera camera;
    std::unique_ptr<marq::track::Tracker> tracker = marq::track::createTracker({});
    marq::app::RunStats stats;
    marq::app::FrameLoop loop{camera, *tracker, nullptr, nullptr, stats};
    marq::EventLoop events;
    CountingNetwork network;
    int fed = 0;  // the fake watchdog notifier
    std::vector<SourceState> changes;
    marq::app::RunHooks hooks;

    Harness() {
        hooks.events = &events;
        hooks.network = &network;
        hooks.progressed = [this] { ++fed; };
        hooks.sourceStateChanged = [this](SourceState s) { changes.push_back(s); };
        loop.setNetwork(&network);
    }

    /// Runs the loop on this thread while `script` runs on another, then
    /// stops it.
    std::uint64_t run(const std::function<void()>& script) {
        std::thread driver([&] {
            script();
            events.requestStop();
        });
        const std::uint64_t done = marq::app::runLoop(loop, camera, events, hooks, -1);
        driver.join();
        return done;
    }
};

TEST(RunLoop, TicksAloneDoNotFeedTheWatchdog) {
    Harness h;
    const std::uint64_t done = h.run([] { std::this_thread::sleep_for(450ms); });
    EXPECT_EQ(done, 0U);
    EXPECT_EQ(h.fed, 0) << "the timer fed the watchdog";
    // The loop was alive all along: its 100 ms timer kept the telemetry going.
    EXPECT_GE(h.network.idles, 3);
    EXPECT_EQ(h.network.lostIdles, 0);
}

TEST(RunLoop, FramesFeedTheWatchdog) {
    Harness h;
    const std::uint64_t done = h.run([&] {
        for (int i = 0; i < 5; ++i) {
            h.camera.post();
            std::this_thread::sleep_for(20ms);
        }
    });
    EXPECT_EQ(done, 5U);
    EXPECT_EQ(h.fed, 5);
    EXPECT_EQ(h.network.frames, 5);
}

TEST(RunLoop, ReconnectAttemptsFeedTheWatchdogWhileTheCameraIsLost) {
    Harness h;
    h.camera.setLost(true);
    const std::uint64_t done = h.run([&] {
        std::this_thread::sleep_for(150ms);
        for (int i = 0; i < 3; ++i) {
            h.camera.post();
            std::this_thread::sleep_for(120ms);
        }
        h.camera.setLost(false);
        h.camera.post();
        std::this_thread::sleep_for(250ms);
    });
    EXPECT_EQ(done, 1U) << "tracking resumes once the camera is back";
    EXPECT_EQ(h.fed, 4) << "3 reconnect attempts and 1 frame";
    EXPECT_GE(h.network.lostIdles, 3) << "the heartbeat says camera lost between attempts";
    ASSERT_EQ(h.changes.size(), 2U);
    EXPECT_EQ(h.changes[0], SourceState::Lost);
    EXPECT_EQ(h.changes[1], SourceState::Streaming);
}

TEST(RunLoop, StallAfterFramesStopsProgressButNotTheTimer) {
    Harness h;
    h.hooks.stallAfterFrames = 2;
    const std::uint64_t done = h.run([&] {
        for (int i = 0; i < 6; ++i) {
            h.camera.post();
            std::this_thread::sleep_for(60ms);
        }
    });
    EXPECT_EQ(done, 2U);
    EXPECT_EQ(h.fed, 2) << "a stalled loop must starve the watchdog";
    EXPECT_GE(h.network.idles, 2) << "while its timer runs on";
}

TEST(RunLoop, CameraLostPictureCarriesItsText) {
    ScriptedCamera camera;
    auto tracker = marq::track::createTracker({});
    marq::app::RunStats stats;
    marq::gfx::CompositorConfig cc;
    cc.width = 64;
    cc.height = 48;
    auto compositor = marq::gfx::createCompositor(cc);
    marq::app::FrameLoop loop(camera, *tracker, compositor.get(), nullptr, stats);
    const marq::gfx::FramebufferView picture = loop.showCameraLost();
    ASSERT_EQ(picture.width, 64);
    int dark = 0, bright = 0;
    for (int y = 0; y < picture.height; ++y) {
        for (int x = 0; x < picture.width; ++x) {
            const std::uint32_t px = picture.pixels[y * picture.stridePixels + x];
            const int green = static_cast<int>((px >> 8) & 0xff);
            dark += green < 40 ? 1 : 0;
            bright += green > 200 ? 1 : 0;
        }
    }
    EXPECT_GT(dark, picture.width * picture.height / 2) << "a dark background";
    EXPECT_GT(bright, 10) << "with white text on it";
}

}  // namespace
