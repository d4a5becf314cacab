// The main loop on recorded video: every stage runs, in order, and the
// statistics say what happened.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "marq/app/frame_loop.h"
#include "marq/app/pipeline.h"
#include "marq/app/run.h"
#include "marq/base/clock.h"
#include "marq/base/error.h"
#include "marq/capture/frame_pool.h"
#include "support/ground_truth.h"

namespace {

using marq::testing::generated;

marq::app::PipelineConfig smallVideoConfig() {
    marq::app::PipelineConfig config;
    config.source.path = generated("small.y4m");
    config.calibration = generated("small.calib.yaml");
    config.tracker.markerSizeM = 0.08;
    return config;
}

TEST(FrameLoop, RunsEveryStageOnEveryFrame) {
    auto pipeline = marq::app::buildPipeline(smallVideoConfig());
    marq::app::RunStats stats;
    marq::app::FrameLoop loop(*pipeline.source, *pipeline.tracker, pipeline.compositor.get(),
                              nullptr, stats);
    std::vector<std::uint64_t> sequences;
    int posed = 0;
    loop.setObserver(
        [&](const marq::capture::Frame& frame, std::span<const marq::track::Detection> found) {
            sequences.push_back(frame.sequence);
            for (const auto& d : found) posed += d.hasPose ? 1 : 0;
        });
    int frames = 0;
    while (loop.runFrame()) ++frames;
    EXPECT_FALSE(loop.runFrame());
    ASSERT_EQ(frames, 24);
    for (std::size_t i = 0; i < sequences.size(); ++i) EXPECT_EQ(sequences[i], i);
    EXPECT_EQ(stats.frames(), 24u);
    for (auto stage :
         {marq::app::Stage::Video, marq::app::Stage::Tracking, marq::app::Stage::Render,
          marq::app::Stage::Overlay, marq::app::Stage::Present, marq::app::Stage::Frame}) {
        const auto p = stats.stagePercentiles(stage);
        EXPECT_TRUE(p.present) << marq::app::stageName(stage);
        EXPECT_GT(p.p95Ms, 0.0);
        EXPECT_GE(p.p95Ms, p.p50Ms);
    }
    // Tracking dominates a frame; the whole frame is at least the tracking time.
    EXPECT_GE(stats.stagePercentiles(marq::app::Stage::Frame).p50Ms,
              stats.stagePercentiles(marq::app::Stage::Tracking).p50Ms);
    EXPECT_GT(posed, 40);
    EXPECT_GT(stats.meanMarkersPerFrame(), 1.5);
}

TEST(FrameLoop, WithoutACompositorRendersNothing) {
    auto config = smallVideoConfig();
    config.compositor.enabled = false;
    config.maxFrames = 5;
    const auto stats = marq::app::runPipeline(config, {});
    EXPECT_EQ(stats.frames(), 5u);
    EXPECT_TRUE(stats.stagePercentiles(marq::app::Stage::Tracking).present);
    EXPECT_FALSE(stats.stagePercentiles(marq::app::Stage::Render).present);
    const auto json = nlohmann::json::parse(stats.toJson());
    EXPECT_EQ(json["frames"], 5);
    EXPECT_FALSE(json["stages"].contains("render"));
    EXPECT_TRUE(json["stages"].contains("tracking"));
}

TEST(FrameLoop, StopsWhenAsked) {
    auto config = smallVideoConfig();
    config.source.loop = true;
    marq::EventLoop events;
    marq::app::RunHooks hooks;
    hooks.events = &events;
    hooks.afterFrame = [&](std::uint64_t done) {
        if (done == 30) events.requestStop();
    };
    bool ready = false;
    hooks.afterFirstFrame = [&] { ready = true; };
    const auto stats = marq::app::runPipeline(config, hooks);
    EXPECT_TRUE(ready);
    EXPECT_EQ(stats.frames(), 30u) << "a looping source goes past its 24 frames";
}

TEST(Pipeline, CalibrationForAnotherAspectRatioIsAnError) {
    marq::CameraModel calib;
    calib.width = 640;
    calib.height = 360;
    calib.fx = calib.fy = 500;
    EXPECT_THAT([&] { marq::app::cameraForVideo(calib, 320, 240); },
                ::testing::ThrowsMessage<marq::Error>(::testing::HasSubstr("aspect ratio")));
    calib.height = 480;
    const auto scaled = marq::app::cameraForVideo(calib, 320, 240);
    EXPECT_DOUBLE_EQ(scaled.fx, 250);
}

TEST(RunStats, PercentilesAreNearestRank) {
    marq::app::RunStats stats(100);
    for (int i = 1; i <= 100; ++i) stats.recordStage(marq::app::Stage::Video, i * 1'000'000LL);
    const auto p = stats.stagePercentiles(marq::app::Stage::Video);
    EXPECT_DOUBLE_EQ(p.p50Ms, 50);
    EXPECT_DOUBLE_EQ(p.p95Ms, 95);
    EXPECT_DOUBLE_EQ(p.maxMs, 100);
}

TEST(RunStats, KeepsTheNewestWindowAndCountsTheWholeRun) {
    marq::app::RunStats stats(10);
    for (int i = 1; i <= 100; ++i) {
        stats.recordStage(marq::app::Stage::Video, i * 1'000'000LL);
        stats.recordFrame(i % 3);
    }
    // The window holds 91..100; the maximum and the counts are the run's.
    const auto p = stats.stagePercentiles(marq::app::Stage::Video);
    EXPECT_DOUBLE_EQ(p.p50Ms, 95);
    EXPECT_DOUBLE_EQ(p.p99Ms, 100);
    EXPECT_DOUBLE_EQ(p.maxMs, 100);
    EXPECT_EQ(stats.frames(), 100u);
    EXPECT_EQ(stats.stageSamples(marq::app::Stage::Video), 100u);
    EXPECT_NEAR(stats.meanMarkersPerFrame(), 1.0, 1e-9);  // 34 ones, 33 twos, 33 zeros
    // Since sample 96: 97..100.
    const auto recent = stats.stagePercentilesSince(marq::app::Stage::Video, 96);
    EXPECT_DOUBLE_EQ(recent.p50Ms, 98);
    EXPECT_DOUBLE_EQ(recent.maxMs, 100);
    EXPECT_FALSE(stats.stagePercentilesSince(marq::app::Stage::Video, 100).present);
    const auto json = nlohmann::json::parse(stats.toJson());
    EXPECT_EQ(json["markers_per_frame"]["histogram"]["0"], 33);
    EXPECT_EQ(json["markers_per_frame"]["max"], 2);
}

}  // namespace

namespace {

// A live-camera-like source: frames carry the time the driver handed them
// over, 2 ms before next() returns them.
class TimestampedSource final : public marq::capture::FrameSource {
public:
    TimestampedSource() : pool_(2, {}), pixels_(64 * 48, 128) {
        info_.width = 64;
        info_.height = 48;
    }
    const marq::capture::StreamInfo& info() const override { return info_; }
    std::string describe() const override { return "test:timestamped"; }
    marq::capture::NextResult next(marq::capture::FrameRef& out,
                                   std::chrono::milliseconds) override {
        if (delivered_ == 5) return marq::capture::NextResult::Ended;
        const std::size_t slot = pool_.findFree();
        marq::capture::Frame& frame = pool_.frameOf(slot);
        frame.width = 64;
        frame.height = 48;
        frame.planeCount = 1;
        frame.planes[0] = {pixels_.data(), 64};
        frame.sequence = delivered_++;
        frame.dequeuedNs = marq::monotonicNs() - 2'000'000;
        out = pool_.publish(slot);
        return marq::capture::NextResult::Frame;
    }

private:
    marq::capture::StreamInfo info_;
    marq::capture::FramePool pool_;
    std::vector<std::uint8_t> pixels_;
    std::uint64_t delivered_ = 0;
};

TEST(FrameLoop, RecordsDequeueToTrackingLatencyForLiveSources) {
    TimestampedSource source;
    auto tracker = marq::track::createTracker({});
    marq::app::RunStats stats;
    marq::app::FrameLoop loop(source, *tracker, nullptr, nullptr, stats);
    while (loop.runFrame()) {
    }
    const auto latency = stats.stagePercentiles(marq::app::Stage::CaptureLatency);
    ASSERT_TRUE(latency.present);
    EXPECT_GE(latency.p50Ms, 2.0);
    EXPECT_LT(latency.p50Ms, 1000.0);
    EXPECT_THAT(stats.toJson(), ::testing::HasSubstr("\"dequeue_to_tracking\""));
}

TEST(FrameLoop, RecordedVideoHasNoCaptureLatency) {
    auto config = smallVideoConfig();
    config.compositor.enabled = false;
    config.maxFrames = 3;
    const auto stats = marq::app::runPipeline(config, {});
    EXPECT_FALSE(stats.stagePercentiles(marq::app::Stage::CaptureLatency).present);
}

}  // namespace

namespace {

// Records when the loop calls the shared state's hooks relative to tracking.
class RecordingNetwork final : public marq::app::FrameNetwork {
public:
    explicit RecordingNetwork(std::vector<std::string>& events) : events_(events) {}
    void sendRequests() override { events_.push_back("send"); }
    void receiveReplies(std::uint64_t sequence,
                        std::span<const marq::track::Detection> detections) override {
        events_.push_back("receive " + std::to_string(sequence) + " " +
                          std::to_string(detections.size()));
    }
    void idle(marq::capture::SourceState) override { events_.push_back("idle"); }

private:
    std::vector<std::string>& events_;
};

TEST(FrameLoop, SendsRequestsBeforeTrackingAndTakesRepliesAfterPresenting) {
    auto pipeline = marq::app::buildPipeline(smallVideoConfig());
    marq::app::RunStats stats;
    marq::app::FrameLoop loop(*pipeline.source, *pipeline.tracker, pipeline.compositor.get(),
                              nullptr, stats);
    std::vector<std::string> events;
    RecordingNetwork network(events);
    loop.setNetwork(&network);
    loop.setObserver(
        [&](const marq::capture::Frame& frame, std::span<const marq::track::Detection> found) {
            events.push_back("tracked " + std::to_string(frame.sequence) + " " +
                             std::to_string(found.size()));
        });
    ASSERT_TRUE(loop.runFrame());
    ASSERT_TRUE(loop.runFrame());
    ASSERT_EQ(events.size(), 6u);
    EXPECT_EQ(events[0], "send");
    EXPECT_EQ(events[1].rfind("tracked 0 ", 0), 0u) << events[1];
    // The replies step sees the frame's own detections, after rendering.
    EXPECT_EQ(events[2], "receive 0 " + events[1].substr(std::string("tracked 0 ").size()));
    EXPECT_EQ(events[3], "send");
    EXPECT_EQ(events[5].rfind("receive 1 ", 0), 0u);
    EXPECT_TRUE(stats.stagePercentiles(marq::app::Stage::Network).present);
    EXPECT_THAT(stats.toJson(), ::testing::HasSubstr("\"network\""));
}

TEST(FrameLoop, WithoutSharedStateThereIsNoNetworkStage) {
    auto config = smallVideoConfig();
    config.maxFrames = 2;
    const auto stats = marq::app::runPipeline(config, {});
    EXPECT_FALSE(stats.stagePercentiles(marq::app::Stage::Network).present);
}

}  // namespace
