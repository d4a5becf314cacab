// The synthetic recorder's ground truth agrees with the pixels it renders.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "marq/base/calibration.h"
#include "marq/base/error.h"
#include "marq/capture/y4m_source.h"
#include "marq/synth/camera_path.h"
#include "marq/synth/frame_stamp.h"
#include "marq/synth/recorder.h"
#include "support/ground_truth.h"

namespace {

using marq::testing::generated;
using marq::testing::loadGroundTruth;

marq::Pose poseOf(const marq::testing::TruthMarker& m) {
    marq::Pose pose;
    for (int i = 0; i < 9; ++i) pose.R(i / 3, i % 3) = m.R[i];
    pose.t = {m.t[0], m.t[1], m.t[2]};
    return pose;
}

TEST(SynthGroundTruth, CornersAreTheProjectionOfThePose) {
    const auto truth = loadGroundTruth(generated("small.json"));
    const auto camera = marq::loadCalibration(generated("small.calib.yaml"));
    EXPECT_EQ(camera.fx, truth.fx);
    EXPECT_EQ(camera.cx, truth.cx);
    int checked = 0;
    for (const auto& frame : truth.frames) {
        for (const auto& m : frame.markers) {
            const auto object = marq::markerCornersInMarkerFrame(truth.markerSize);
            for (int c = 0; c < 4; ++c) {
                const auto p = camera.project(poseOf(m).apply(object[c]));
                ASSERT_TRUE(p);
                EXPECT_NEAR(p->x(), m.corners[c][0], 2e-5);
                EXPECT_NEAR(p->y(), m.corners[c][1], 2e-5);
                ++checked;
            }
        }
    }
    EXPECT_GT(checked, 200);
}

// The black border ring lies between 3/8 and 1/2 of the marker edge from the
// centre; the white quiet zone between 1/2 and 5/8.
TEST(SynthGroundTruth, PixelsShowTheBorderAndQuietZoneWhereTheTruthSaysSo) {
    const auto truth = loadGroundTruth(generated("small.json"));
    const auto camera = marq::loadCalibration(generated("small.calib.yaml"));
    marq::capture::Y4mSource source(generated("small.y4m"));
    marq::capture::FrameRef frame;
    int samples = 0;
    for (const auto& t : truth.frames) {
        ASSERT_TRUE(nextFrame(source, frame));
        auto luma = [&](const marq::Vec2& p) {
            const int x = static_cast<int>(std::lround(p.x()));
            const int y = static_cast<int>(std::lround(p.y()));
            return frame->luma().data[y * frame->luma().stride + x];
        };
        for (const auto& m : t.markers) {
            if (!m.fullyVisible) continue;
            const marq::Pose pose = poseOf(m);
            const double s = truth.markerSize;
            for (double along = -0.3; along <= 0.3; along += 0.15) {
                for (int side = 0; side < 4; ++side) {
                    auto at = [&](double radius) {
                        const marq::Vec3 local = side == 0   ? marq::Vec3(along * s, -radius * s, 0)
                                                 : side == 1 ? marq::Vec3(radius * s, along * s, 0)
                                                 : side == 2
                                                     ? marq::Vec3(along * s, radius * s, 0)
                                                     : marq::Vec3(-radius * s, along * s, 0);
                        return *camera.project(pose.apply(local));
                    };
                    EXPECT_LT(luma(at(0.4375)), 90) << "frame " << t.frame << " id " << m.id;
                    EXPECT_GT(luma(at(0.5625)), 160) << "frame " << t.frame << " id " << m.id;
                    samples += 2;
                }
            }
        }
    }
    EXPECT_GT(samples, 1000);
}

TEST(SynthRecorder, IsDeterministicAndWritesAllThreeFiles) {
    const auto dir = std::filesystem::path(::testing::TempDir()) / "synth_determinism";
    std::filesystem::create_directories(dir);
    marq::synth::SynthOptions options;
    options.width = 128;
    options.height = 96;
    options.frames = 3;
    options.effects.noiseSigma = 3;
    options.seed = 11;
    auto read = [](const std::filesystem::path& p) {
        std::ifstream in(p, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    int progressCalls = 0;
    const auto a = marq::synth::recordSynthetic(options, dir / "a.y4m", [&](int done, int total) {
        EXPECT_EQ(total, 3);
        EXPECT_EQ(done, ++progressCalls);
    });
    const auto b = marq::synth::recordSynthetic(options, dir / "b.y4m", {});
    EXPECT_EQ(progressCalls, 3);
    EXPECT_EQ(read(a.video), read(b.video));
    EXPECT_EQ(a.groundTruth, dir / "a.json");
    EXPECT_EQ(a.calibration, dir / "a.calib.yaml");
    EXPECT_TRUE(std::filesystem::exists(a.groundTruth));
    EXPECT_FALSE(std::filesystem::exists(dir / "a.y4m.partial"));
    marq::capture::Y4mSource source(a.video);
    EXPECT_EQ(source.info().frameCount, 3);
    EXPECT_EQ(source.info().format, marq::capture::PixelFormat::Yuv420);

    options.seed = 12;
    const auto c = marq::synth::recordSynthetic(options, dir / "c.y4m", {});
    EXPECT_NE(read(a.video), read(c.video)) << "the seed must change the noise";
}

TEST(SynthRecorder, RejectsImpossibleOptions) {
    const auto out = std::filesystem::path(::testing::TempDir()) / "bad.y4m";
    marq::synth::SynthOptions options;
    options.width = 10;
    EXPECT_THAT([&] { marq::synth::recordSynthetic(options, out, {}); },
                ::testing::ThrowsMessage<marq::Error>(::testing::HasSubstr("image size")));
    options = {};
    options.effects.lightGain = 0;
    EXPECT_THAT([&] { marq::synth::recordSynthetic(options, out, {}); },
                ::testing::ThrowsMessage<marq::Error>(::testing::HasSubstr("--low-light")));
    options = {};
    EXPECT_THAT([&] { marq::synth::recordSynthetic(options, out.string() + ".png", {}); },
                ::testing::ThrowsMessage<marq::Error>(::testing::HasSubstr(".y4m")));
}

TEST(CameraPath, LooksAtTheTargetWithTheBoardUpright) {
    const marq::Pose pose = marq::synth::lookAt({0, 0, 0.5}, {0, 0, 0}, 0.0);
    const marq::Vec3 centre = pose.apply({0, 0, 0});
    EXPECT_NEAR(centre.x(), 0, 1e-12);
    EXPECT_NEAR(centre.y(), 0, 1e-12);
    EXPECT_NEAR(centre.z(), 0.5, 1e-12);
    // Board +y (up) is image up, i.e. camera -y.
    EXPECT_LT(pose.apply({0, 0.1, 0}).y(), 0);
    EXPECT_GT(pose.apply({0.1, 0, 0}).x(), 0);
    for (double phase = 0; phase < 1; phase += 0.05) {
        const marq::Pose p = marq::synth::orbitPose(phase);
        EXPECT_NEAR(p.R.determinant(), 1.0, 1e-9);
        EXPECT_GT(p.apply({0, 0, 0}).z(), 0.3);
    }
}

}  // namespace

namespace {

TEST(FrameStamp, RoundTripsOnEveryFrameNumberPattern) {
    for (int width : {160, 320, 640, 1280}) {
        const int height = width * 3 / 4;
        const int stride = width + 32;
        std::vector<std::uint8_t> luma(static_cast<std::size_t>(stride) * height, 128);
        for (std::uint32_t n : {0U, 1U, 2U, 255U, 256U, 12345U, 43690U, 65535U}) {
            marq::synth::drawFrameStamp(luma.data(), width, height, stride, n);
            EXPECT_EQ(marq::synth::readFrameStamp(luma.data(), width, height, stride), n)
                << width << " " << n;
        }
    }
}

TEST(FrameStamp, SurvivesBlurNoiseAndAnInterleavedLayout) {
    // YUYV-like: luma every second byte.
    const int width = 640, height = 480, stride = 2 * width;
    std::vector<std::uint8_t> planar(static_cast<std::size_t>(width) * height, 90);
    marq::synth::drawFrameStamp(planar.data(), width, height, width, 4242);
    std::vector<std::uint8_t> yuyv(static_cast<std::size_t>(stride) * height, 128);
    std::uint32_t noise = 1;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            // Horizontal 3-tap blur plus +-8 grey levels of noise.
            const int left = planar[y * width + std::max(0, x - 1)];
            const int right = planar[y * width + std::min(width - 1, x + 1)];
            noise = noise * 1103515245U + 12345U;
            const int value = (left + 2 * planar[y * width + x] + right) / 4 +
                              static_cast<int>((noise >> 16) % 17) - 8;
            yuyv[y * stride + 2 * x] = static_cast<std::uint8_t>(std::clamp(value, 0, 255));
        }
    }
    EXPECT_EQ(marq::synth::readFrameStamp(yuyv.data(), width, height, stride, 2), 4242U);
}

TEST(FrameStamp, AbsentStampIsNotRead) {
    std::vector<std::uint8_t> grey(320 * 240, 128);
    EXPECT_FALSE(marq::synth::readFrameStamp(grey.data(), 320, 240, 320));
}

TEST(SynthRecorder, StampsFrameNumbersWhenAsked) {
    const auto dir = std::filesystem::path(::testing::TempDir()) / "synth_stamp";
    std::filesystem::create_directories(dir);
    marq::synth::SynthOptions options;
    options.width = 320;
    options.height = 240;
    options.frames = 5;
    options.stampFrameNumber = true;
    const auto out = marq::synth::recordSynthetic(options, dir / "stamped.y4m", {});
    marq::capture::Y4mSource source(out.video);
    marq::capture::FrameRef frame;
    std::uint32_t expected = 0;
    while (nextFrame(source, frame)) {
        EXPECT_EQ(marq::synth::readFrameStamp(frame->luma().data, frame->width, frame->height,
                                              frame->luma().stride),
                  expected++);
    }
    EXPECT_EQ(expected, 5U);
}

}  // namespace
