// Packed RGB cameras end to end. A rendered grey clip is converted into
// RGB24, BGR24 and RGB565 raw recordings (tinted colours whose BT.601 luma
// is the grey level, so the luminance must come back exactly), replayed by
// the real RawSource and tracked through app::FrameLuma and app::FrameLoop:
// the same markers at the same corners as the grey clip, the grey formats
// untouched, and no allocation per frame on the RGB path.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "capture_test_util.h"
#include "marq/app/frame_loop.h"
#include "marq/app/pipeline.h"
#include "marq/base/error.h"
#include "marq/capture/raw_recording.h"
#include "marq/capture/y4m_source.h"
#include "marq/synth/recorder.h"
#include "marq/track/tracker.h"
#include "support/alloc_counter.h"

namespace marq::capture {
namespace {

using test::ScratchDir;

// BT.601 as the formula, independent of the converter's tables.
int bt601(int r, int g, int b) { return (299 * r + 587 * g + 114 * b + 500) / 1000; }
int expand5(int v) { return (v << 3) | (v >> 2); }
int expand6(int v) { return (v << 2) | (v >> 4); }

/// For every grey level, a tinted colour with exactly that luma: warm
/// (red up, blue down) as far as the channels allow, so a swapped byte
/// order or a wrong weight changes the luminance.
struct Tints {
    std::array<std::array<std::uint8_t, 3>, 256> rgb{};  ///< R, G, B
    std::array<std::uint16_t, 256> rgb565{};

    Tints() {
        for (int v = 0; v < 256; ++v) {
            bool found = false;
            for (int t = 40; t >= 0 && !found; --t) {
                const int r = std::min(255, v + t), b = std::max(0, v - t);
                for (int g = 0; g < 256 && !found; ++g) {
                    if (bt601(r, g, b) != v) continue;
                    rgb[v] = {static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g),
                              static_cast<std::uint8_t>(b)};
                    found = true;
                }
            }
            int bestSpread = -1000;
            for (int word = 0; word < 65536; ++word) {
                const int r = expand5(word >> 11), g = expand6((word >> 5) & 63),
                          b = expand5(word & 31);
                if (bt601(r, g, b) == v && r - b > bestSpread) {
                    bestSpread = r - b;
                    rgb565[v] = static_cast<std::uint16_t>(word);
                }
            }
            EXPECT_TRUE(found && bestSpread > -1000) << "no colour of luma " << v;
        }
    }
};

const Tints& tints() {
    static const Tints table;
    return table;
}

/// The grey clip's frames as packed `format` pixels in a raw recording.
std::filesystem::path convertClip(const std::filesystem::path& y4m, PixelFormat format,
                                  const std::filesystem::path& out) {
    Y4mSource grey(y4m);
    StreamInfo info = grey.info();
    info.format = format;
    RawRecorder recorder(out, info);
    const int step = bytesPerPixel(format);
    std::vector<std::uint8_t> pixels(static_cast<std::size_t>(info.width) * info.height * step);
    FrameRef frame;
    while (nextFrame(grey, frame)) {
        const Plane& y = frame->luma();
        for (int row = 0; row < info.height; ++row) {
            std::uint8_t* dst = pixels.data() + static_cast<std::size_t>(row) * info.width * step;
            for (int x = 0; x < info.width; ++x, dst += step) {
                const std::uint8_t v = y.data[row * y.stride + x];
                const auto& c = tints().rgb[v];
                if (format == PixelFormat::Rgb24) std::memcpy(dst, c.data(), 3);
                if (format == PixelFormat::Bgr24) {
                    dst[0] = c[2];
                    dst[1] = c[1];
                    dst[2] = c[0];
                }
                if (format == PixelFormat::Rgb565) {
                    dst[0] = static_cast<std::uint8_t>(tints().rgb565[v] & 0xff);
                    dst[1] = static_cast<std::uint8_t>(tints().rgb565[v] >> 8);
                }
            }
        }
        Frame packed = *frame;
        packed.format = format;
        packed.planes = {};
        packed.planes[0] = Plane{pixels.data(), info.width * step, step};
        packed.planeCount = 1;
        recorder.write(packed);
    }
    recorder.close();
    return out;
}

struct Clip {
    ScratchDir dir;
    std::filesystem::path grey;
    Clip() {
        synth::SynthOptions options;
        options.width = 320;
        options.height = 240;
        options.frames = 6;
        options.mono = true;
        options.supersampling = 2;
        grey = synth::recordSynthetic(options, dir / "clip.y4m", {}).video;
    }
};

using FrameDetections = std::vector<std::vector<track::Detection>>;

FrameDetections trackAll(FrameSource& source, app::FrameLuma& luma,
                         std::vector<std::vector<std::uint8_t>>* lumaPlanes = nullptr) {
    track::TrackerConfig config;
    auto tracker = track::createTracker(config);
    FrameDetections all;
    FrameRef frame;
    while (nextFrame(source, frame)) {
        const track::LumaView view = luma.view(*frame);
        const auto found = tracker->detect(view);
        all.emplace_back(found.begin(), found.end());
        if (lumaPlanes) {
            auto& plane = lumaPlanes->emplace_back();
            for (int y = 0; y < view.height; ++y)
                for (int x = 0; x < view.width; ++x) plane.push_back(view.at(x, y));
        }
    }
    return all;
}

TEST(PackedRgbReplay, TracksTheSameMarkersAtTheSameCornersAsTheGreyClip) {
    const Clip clip;
    app::FrameLuma greyLuma;
    Y4mSource greySource(clip.grey);
    std::vector<std::vector<std::uint8_t>> greyPlanes;
    const FrameDetections grey = trackAll(greySource, greyLuma, &greyPlanes);
    ASSERT_EQ(grey.size(), 6u);
    std::size_t greyMarkers = 0;
    for (const auto& frame : grey) greyMarkers += frame.size();
    ASSERT_GE(greyMarkers, 12u) << "the clip must show markers for the comparison to mean much";
    EXPECT_EQ(greyLuma.converted(), 0u) << "grey is read in place";

    for (PixelFormat format : {PixelFormat::Rgb24, PixelFormat::Bgr24, PixelFormat::Rgb565}) {
        const std::string name(pixelFormatName(format));
        SCOPED_TRACE(name);
        RawSource source(convertClip(clip.grey, format, clip.dir / (name + ".raw")));
        ASSERT_EQ(source.info().format, format);
        app::FrameLuma luma;
        std::vector<std::vector<std::uint8_t>> planes;
        const FrameDetections got = trackAll(source, luma, &planes);
        ASSERT_EQ(got.size(), grey.size());
        EXPECT_EQ(luma.converted(), grey.size());
        double worst = 0;
        std::size_t markers = 0;
        for (std::size_t f = 0; f < got.size(); ++f) {
            EXPECT_EQ(planes[f], greyPlanes[f]) << "luminance of frame " << f;
            ASSERT_EQ(got[f].size(), grey[f].size()) << "markers in frame " << f;
            for (std::size_t i = 0; i < got[f].size(); ++i) {
                EXPECT_EQ(got[f][i].id, grey[f][i].id);
                for (int c = 0; c < 4; ++c)
                    worst = std::max(worst, (got[f][i].corners[c] - grey[f][i].corners[c]).norm());
                ++markers;
            }
        }
        EXPECT_LT(worst, 0.02);
        std::printf("%s: %zu markers in %zu frames, corners within %.4f px of the grey clip's\n",
                    name.c_str(), markers, got.size(), worst);
    }
}

TEST(PackedRgbReplay, GreyAndYuvFramesPassThroughUntouched) {
    const Clip clip;
    Y4mSource source(clip.grey);
    app::FrameLuma luma;
    FrameRef frame;
    ASSERT_TRUE(nextFrame(source, frame));
    EXPECT_EQ(&luma.luminanceOf(*frame), &*frame) << "no copy for a format read in place";
    EXPECT_EQ(luma.view(*frame).pixels, frame->luma().data);
    EXPECT_EQ(luma.converted(), 0u);
}

TEST(PackedRgbReplay, RgbFramesHaveNoLuminancePlaneToReadInPlace) {
    const Clip clip;
    RawSource source(convertClip(clip.grey, PixelFormat::Rgb565, clip.dir / "a.raw"));
    FrameRef frame;
    ASSERT_TRUE(nextFrame(source, frame));
    EXPECT_THAT([&] { app::lumaViewOf(*frame); },
                ::testing::ThrowsMessage<Error>(
                    ::testing::HasSubstr("rgb565, which has no luminance plane")));
    app::FrameLuma luma;
    const Frame& grey = luma.luminanceOf(*frame);
    EXPECT_EQ(grey.format, PixelFormat::Grey);
    EXPECT_EQ(grey.sequence, frame->sequence);
    EXPECT_EQ(grey.timestampNs, frame->timestampNs);
    EXPECT_EQ(grey.width, 320);
    EXPECT_EQ(grey.luma().stride, 320);
}

// The whole frame (replay, conversion, tracking, software compositor) on
// an RGB recording: detections as on grey, nothing allocated per frame.
TEST(PackedRgbReplay, FrameLoopRunsRgbRecordingsWithoutAllocatingPerFrame) {
    const Clip clip;
    for (PixelFormat format : {PixelFormat::Rgb24, PixelFormat::Rgb565}) {
        const std::string name(pixelFormatName(format));
        SCOPED_TRACE(name);
        app::PipelineConfig config;
        config.source.kind = SourceKind::Raw;
        config.source.path = convertClip(clip.grey, format, clip.dir / (name + ".raw"));
        config.source.loop = true;
        auto pipeline = app::buildPipeline(config);
        ASSERT_NE(pipeline.compositor, nullptr);
        app::RunStats stats;
        app::FrameLoop loop(*pipeline.source, *pipeline.tracker, pipeline.compositor.get(), nullptr,
                            stats);
        int markers = 0;
        loop.setObserver([&](const Frame& frame, std::span<const track::Detection> found) {
            EXPECT_EQ(frame.format, format) << "observers see the frame as captured";
            markers += static_cast<int>(found.size());
        });
        for (int i = 0; i < 3; ++i) ASSERT_TRUE(loop.runFrame());
        marq::test::startCountingAllocations();
        constexpr int kFrames = 24;
        int frames = 0;
        for (; frames < kFrames && loop.runFrame(); ++frames) {
        }
        const long allocations = marq::test::stopCountingAllocations();
        EXPECT_EQ(frames, kFrames);
        EXPECT_EQ(allocations, 0) << "over " << kFrames << " " << name << " frames";
        EXPECT_GT(markers, 2 * (kFrames + 3));
        std::printf("%s: %d frames through the loop, %ld allocations, tracking p50 %.3f ms\n",
                    name.c_str(), frames + 3, allocations,
                    stats.stagePercentiles(app::Stage::Tracking).p50Ms);
    }
}

}  // namespace
}  // namespace marq::capture
