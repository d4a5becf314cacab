// The `ui:` and `display.profiling` configuration keys: the pipeline marq
// replay and marqd share draws the widget layer after the overlay — the red
// frame in exactly the frames where the tracker saw a marker, and the
// profiling overlay's box once a refresh window has passed.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "marq/app/config.h"
#include "marq/app/frame_loop.h"
#include "marq/app/pipeline.h"
#include "marq/base/clock.h"

namespace marq::app {
namespace {

const std::filesystem::path kGenerated = MARQ_GENERATED_DIR;

TEST(UiConfig, ReplayDrawsTheRedFrameWhileMarkersAreSeenAndTheProfiler) {
    const auto dir = kGenerated / "ui_replay";
    std::filesystem::create_directories(dir);
    const auto file = dir / "ui.yaml";
    std::ofstream(file)
        << "source:\n  path: " << (kGenerated / "small.y4m").string()
        << "\n  loop: true\ncamera:\n  calibration: " << (kGenerated / "small.calib.yaml").string()
        << "\ntracker:\n  marker_size: 0.08\nui: "
        << (std::filesystem::path(MARQ_TEST_DATA_DIR) / "ui" / "handheld.xml").string()
        << "\ndisplay:\n  profiling: true\n";
    const PipelineConfig config = loadPipelineConfig(file);
    ASSERT_TRUE(config.ui.has_value());
    EXPECT_TRUE(config.display.profiling);
    Pipeline pipeline = buildPipeline(config);
    ASSERT_NE(pipeline.ui, nullptr);
    EXPECT_EQ(pipeline.ui->layoutArea(), (gfx::Rect{0, 0, 320, 240}));

    RunStats stats(512);
    FrameLoop loop(*pipeline.source, *pipeline.tracker, pipeline.compositor.get(), nullptr, stats);
    loop.setUi(pipeline.ui.get());
    std::size_t seen = 0;
    int videoBlueAtBox = 0;  // the video background's blue at (5, 45)
    loop.setObserver([&](const capture::Frame& frame, std::span<const track::Detection> d) {
        seen = d.size();
        ASSERT_EQ(frame.format, capture::PixelFormat::Yuv420);
        const int y = frame.luma().data[45 * frame.luma().stride + 5];
        const int cb = frame.planes[1].data[22 * frame.planes[1].stride + 2];
        // BT.601 limited range (docs/gfx.md): B = 1.164384 (Y - 16) + 2.017232 (Cb - 128).
        videoBlueAtBox = static_cast<int>(
            std::lround(std::clamp(1.164384 * (y - 16) + 2.017232 * (cb - 128), 0.0, 255.0)));
    });
    int withMarkers = 0, without = 0;
    const std::int64_t start = monotonicNs();
    // Past one profiling window (0.5 s) whatever the machine's speed (a quiet
    // host replays this clip at over 1000 fps), and at least 40 frames.
    for (int i = 0; i < 1'000'000 && (i < 40 || monotonicNs() - start < 700'000'000); ++i) {
        ASSERT_TRUE(loop.runFrame());
        const gfx::FramebufferView picture = pipeline.compositor->finish();
        const bool red = picture.at(1, 120) == gfx::rgb(255, 0, 0) &&
                         picture.at(318, 120) == gfx::rgb(255, 0, 0);
        EXPECT_EQ(red, seen > 0) << "frame " << i << ": " << seen << " markers, picture "
                                 << std::hex << picture.at(1, 120) << " " << picture.at(318, 120)
                                 << " layer " << pipeline.ui->layer().pixel(1, 120) << std::dec;
        (seen > 0 ? withMarkers : without) += 1;
    }
    EXPECT_GT(withMarkers, 0);
    // The profiler's translucent black box (alpha 0xA0) over the video.
    const gfx::FramebufferView picture = pipeline.compositor->finish();
    const int expected = (videoBlueAtBox * 95 + 127) / 255;
    EXPECT_NEAR(static_cast<int>(picture.at(5, 45) & 0xFF), expected, 1)
        << "video blue " << videoBlueAtBox;
    std::cout << "ui replay: " << withMarkers << " frames with markers, " << without
              << " without\n";
}

}  // namespace
}  // namespace marq::app
