// The tracking interface on rendered video with known ground truth.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "marq/base/calibration.h"
#include "marq/base/error.h"
#include "marq/capture/y4m_source.h"
#include "marq/track/tracker.h"
#include "support/ground_truth.h"

namespace {

using marq::testing::generated;
using marq::testing::loadGroundTruth;

marq::track::LumaView lumaOf(const marq::capture::Frame& frame) {
    return {frame.luma().data, frame.width, frame.height, frame.luma().stride, 1};
}

double cornerDistance(const marq::Vec2& a, const std::array<double, 2>& b) {
    return std::hypot(a.x() - b[0], a.y() - b[1]);
}

struct Accuracy {
    int visible = 0, detected = 0, wrongId = 0;
    double worstCornerPx = 0, worstTranslationM = 0;
};

Accuracy measure(const std::string& name, bool withPose, const std::string& backend = "apriltag") {
    const auto truth = loadGroundTruth(generated(name + ".json"));
    marq::track::TrackerConfig config;
    config.backend = backend;
    if (withPose) {
        config.camera = marq::loadCalibration(generated(name + ".calib.yaml"));
        config.markerSizeM = truth.markerSize;
    }
    auto tracker = marq::track::createTracker(config);
    marq::capture::Y4mSource source(generated(name + ".y4m"));
    marq::capture::FrameRef frame;
    Accuracy acc;
    std::size_t index = 0;
    while (nextFrame(source, frame)) {
        const auto found = tracker->detect(lumaOf(*frame));
        for (const auto& d : found) {
            bool known = false;
            for (const auto& m : truth.frames.at(index).markers) known = known || m.id == d.id;
            if (!known) ++acc.wrongId;
        }
        for (const auto& m : truth.frames.at(index).markers) {
            if (!m.fullyVisible) continue;
            ++acc.visible;
            for (const auto& d : found) {
                if (d.id != m.id) continue;
                ++acc.detected;
                for (int c = 0; c < 4; ++c)
                    acc.worstCornerPx =
                        std::max(acc.worstCornerPx, cornerDistance(d.corners[c], m.corners[c]));
                if (withPose) {
                    EXPECT_TRUE(d.hasPose);
                    const double dt =
                        std::hypot(d.markerToCamera.t.x() - m.t[0], d.markerToCamera.t.y() - m.t[1],
                                   d.markerToCamera.t.z() - m.t[2]);
                    acc.worstTranslationM = std::max(acc.worstTranslationM, dt);
                }
            }
        }
        ++index;
    }
    EXPECT_EQ(index, truth.frames.size());
    return acc;
}

TEST(AprilTagTracker, FindsEveryFullyVisibleMarkerWithCornersWithinOnePixel) {
    const Accuracy acc = measure("small", false);
    ASSERT_GT(acc.visible, 40);
    EXPECT_EQ(acc.detected, acc.visible);
    EXPECT_EQ(acc.wrongId, 0);
    EXPECT_LT(acc.worstCornerPx, 1.0);
}

TEST(AprilTagTracker, PosesMatchGroundTruthWithinACentimetre) {
    const Accuracy acc = measure("small", true);
    EXPECT_EQ(acc.detected, acc.visible);
    EXPECT_LT(acc.worstTranslationM, 0.01);
}

TEST(AprilTagTracker, ReadsMonoVideo) {
    const Accuracy acc = measure("small_mono", false);
    ASSERT_GT(acc.visible, 5);
    EXPECT_EQ(acc.detected, acc.visible);
}

TEST(AprilTagTracker, CopesWithNoiseBlurLowLightAndVignetting) {
    const Accuracy acc = measure("hard", false);
    ASSERT_GT(acc.visible, 20);
    // The reference backend is expected to lose a few markers here; the
    // project's own tracker must do better (its issue sets that bar).
    EXPECT_GE(acc.detected, acc.visible * 8 / 10);
    EXPECT_EQ(acc.wrongId, 0);
    EXPECT_LT(acc.worstCornerPx, 1.5);
}

TEST(MarqTracker, FindsEveryFullyVisibleMarkerWithCornersWithinHalfAPixel) {
    const Accuracy acc = measure("small", false, "marq");
    ASSERT_GT(acc.visible, 40);
    EXPECT_EQ(acc.detected, acc.visible);
    EXPECT_EQ(acc.wrongId, 0);
    EXPECT_LT(acc.worstCornerPx, 0.5);
}

TEST(MarqTracker, PosesMatchGroundTruthWithinACentimetre) {
    const Accuracy acc = measure("small", true, "marq");
    EXPECT_EQ(acc.detected, acc.visible);
    EXPECT_LT(acc.worstTranslationM, 0.01);
}

TEST(MarqTracker, ReadsMonoVideo) {
    const Accuracy acc = measure("small_mono", false, "marq");
    ASSERT_GT(acc.visible, 5);
    EXPECT_EQ(acc.detected, acc.visible);
}

TEST(MarqTracker, FindsMoreThanTheReferenceUnderNoiseBlurLowLightAndVignetting) {
    const Accuracy reference = measure("hard", false, "apriltag");
    const Accuracy acc = measure("hard", false, "marq");
    ASSERT_GT(acc.visible, 20);
    EXPECT_GE(acc.detected, reference.detected);
    EXPECT_EQ(acc.wrongId, 0);
    EXPECT_LT(acc.worstCornerPx, 1.0);
}

// Configurations built in code meet the ranges of the configuration file's
// tracker section (the same table), with the key's name in the message.
TEST(Tracker, RefusesOutOfRangeSettingsByTheirConfigurationKey) {
    struct Case {
        void (*set)(marq::track::TrackerConfig&);
        const char* message;
    };
    const Case cases[] = {
        {[](marq::track::TrackerConfig& c) { c.maxBitErrors = 4; },
         "tracker.max_bit_errors must be 0..3, got 4"},
        {[](marq::track::TrackerConfig& c) { c.threads = 0; },
         "tracker.threads must be 1..64, got 0"},
        {[](marq::track::TrackerConfig& c) { c.fullFrameInterval = 0; },
         "tracker.full_frame_interval must be 1..1000 (frames), got 0"},
        {[](marq::track::TrackerConfig& c) { c.templateMinConfidence = 0; },
         "tracker.template_min_confidence must be in (0, 1] (correlation), got 0"},
        {[](marq::track::TrackerConfig& c) { c.markerSizeM = -0.1; },
         "tracker.marker_size must be positive (metres), got -0.1"},
    };
    for (const Case& c : cases) {
        marq::track::TrackerConfig config;
        c.set(config);
        EXPECT_THAT([&] { marq::track::createTracker(config); },
                    ::testing::ThrowsMessage<marq::Error>(::testing::HasSubstr(c.message)));
    }
}

TEST(AprilTagTracker, EmptyPictureHasNoDetections) {
    std::vector<std::uint8_t> grey(320 * 240, 128);
    auto tracker = marq::track::createTracker({});
    EXPECT_TRUE(tracker->detect({grey.data(), 320, 240, 320, 1}).empty());
}

TEST(AprilTagTracker, RejectsViewsItCannotRead) {
    std::vector<std::uint8_t> yuyv(320 * 240 * 2, 128);
    auto tracker = marq::track::createTracker({});
    EXPECT_THAT(
        [&] {
            tracker->detect({yuyv.data(), 320, 240, 100, 1});
        },
        ::testing::ThrowsMessage<marq::Error>(::testing::HasSubstr("stride 100")));
    EXPECT_THAT(
        [&] {
            tracker->detect({yuyv.data(), 320, 240, 640, 0});
        },
        ::testing::ThrowsMessage<marq::Error>(::testing::HasSubstr("pixel step 0")));
}

TEST(AprilTagTracker, PackedLuminanceGivesTheSameDetectionsAsPlanar) {
    marq::capture::Y4mSource source(generated("small.y4m"));
    marq::capture::FrameRef frame;
    ASSERT_TRUE(nextFrame(source, frame));
    const int w = frame->width, h = frame->height;
    // The same picture laid out as YUYV: luminance in every second byte.
    std::vector<std::uint8_t> yuyv(static_cast<std::size_t>(w) * h * 2, 128);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            yuyv[(static_cast<std::size_t>(y) * w + x) * 2] =
                frame->luma().data[y * frame->luma().stride + x];
        }
    }
    auto planarTracker = marq::track::createTracker({});
    auto packedTracker = marq::track::createTracker({});
    const auto planar = planarTracker->detect(lumaOf(*frame));
    const auto packed = packedTracker->detect({yuyv.data(), w, h, 2 * w, 2});
    ASSERT_GE(planar.size(), 2u);
    ASSERT_EQ(packed.size(), planar.size());
    for (std::size_t i = 0; i < planar.size(); ++i) {
        EXPECT_EQ(packed[i].id, planar[i].id);
        for (int c = 0; c < 4; ++c) EXPECT_EQ(packed[i].corners[c], planar[i].corners[c]);
    }
}

TEST(TrackerFactory, RejectsBadConfiguration) {
    marq::track::TrackerConfig config;
    config.backend = "opencv";
    EXPECT_THAT([&] { marq::track::createTracker(config); },
                ::testing::ThrowsMessage<marq::Error>(::testing::HasSubstr("known: apriltag")));
    config = {};
    config.markerSizeM = -1;
    EXPECT_THROW(marq::track::createTracker(config), marq::Error);
    config = {};
    config.maxBitErrors = 9;
    EXPECT_THROW(marq::track::createTracker(config), marq::Error);
    EXPECT_THAT([] { marq::track::parseFamily("tag99"); },
                ::testing::ThrowsMessage<marq::Error>(::testing::HasSubstr("known: tag36h11")));
}

}  // namespace
