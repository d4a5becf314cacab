// RotatingSource: quarter turns of every capture format into upright frames,
// checked pixel by pixel against the turn's definition, through four turns
// back to the original, with the tracker on a turned synthetic video, and
// for allocations per frame.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "capture_test_util.h"
#include "marq/base/error.h"
#include "marq/capture/raw_recording.h"
#include "marq/capture/rotating_source.h"
#include "marq/capture/y4m_source.h"
#include "marq/synth/recorder.h"
#include "marq/track/tracker.h"
#include "support/alloc_counter.h"
#include "support/ground_truth.h"

namespace marq::capture {
namespace {

using test::ScratchDir;

// Distinct values per position and frame, so a sample read from the wrong
// place shows.
std::uint8_t lumaAt(int x, int y, int f) {
    return static_cast<std::uint8_t>(x * 3 + y * 5 + f * 11);
}
std::uint8_t cbAt(int cx, int cy) { return static_cast<std::uint8_t>(cx * 7 + cy * 2 + 40); }
std::uint8_t crAt(int cx, int cy) { return static_cast<std::uint8_t>(cx + cy * 9 + 90); }
// Byte `b` of a packed RGB pixel: each byte differs, so a pixel whose bytes
// were split or reordered shows.
std::uint8_t packedByteAt(int x, int y, int f, int b) {
    return static_cast<std::uint8_t>(lumaAt(x, y, f) + b * 67);
}

// A raw recording (raw_recording.h) of `frames` frames of `format`.
std::filesystem::path writeRaw(const ScratchDir& dir, int w, int h, PixelFormat format,
                               int frames) {
    const auto file = dir / (std::string(pixelFormatName(format)) + ".raw");
    std::string bytes;
    for (int f = 0; f < frames; ++f) {
        if (isPackedRgb(format)) {
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    for (int b = 0; b < bytesPerPixel(format); ++b)
                        bytes += static_cast<char>(packedByteAt(x, y, f, b));
            continue;
        }
        if (format == PixelFormat::Yuyv) {
            for (int y = 0; y < h; ++y) {
                for (int x = 0; x < w; x += 2) {
                    bytes += static_cast<char>(lumaAt(x, y, f));
                    bytes += static_cast<char>(cbAt(x / 2, y));
                    bytes += static_cast<char>(lumaAt(x + 1, y, f));
                    bytes += static_cast<char>(crAt(x / 2, y));
                }
            }
            continue;
        }
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) bytes += static_cast<char>(lumaAt(x, y, f));
        if (format == PixelFormat::Yuv420) {
            for (int y = 0; y < h / 2; ++y)
                for (int x = 0; x < w / 2; ++x) bytes += static_cast<char>(cbAt(x, y));
            for (int y = 0; y < h / 2; ++y)
                for (int x = 0; x < w / 2; ++x) bytes += static_cast<char>(crAt(x, y));
        } else if (format == PixelFormat::Nv12) {
            for (int y = 0; y < h / 2; ++y) {
                for (int x = 0; x < w / 2; ++x) {
                    bytes += static_cast<char>(cbAt(x, y));
                    bytes += static_cast<char>(crAt(x, y));
                }
            }
        }
    }
    test::writeFile(file, bytes);
    std::string index = "marq-raw 1 " + std::to_string(w) + " " + std::to_string(h) + " " +
                        std::string(pixelFormatName(format)) + " 30 1 " +
                        std::to_string(bytes.size() / frames) + "\n";
    for (int f = 0; f < frames; ++f)
        index += std::to_string(f) + " " + std::to_string(f * 33'333'333LL) + "\n";
    test::writeFile(file.string() + ".idx", index);
    return file;
}

// The source pixel that output pixel (x, y) of a picture turned by `degrees`
// clockwise shows; w and h are the source's size.
std::array<int, 2> sourceOf(int x, int y, int w, int h, int degrees) {
    switch (degrees) {
        case 90: return {y, h - 1 - x};
        case 180: return {w - 1 - x, h - 1 - y};
        default: return {w - 1 - y, x};
    }
}

struct Case {
    PixelFormat format;
    int degrees;
};

class Turns : public ::testing::TestWithParam<Case> {};

TEST_P(Turns, EverySampleComesFromWhereTheTurnSays) {
    const auto [format, degrees] = GetParam();
    ScratchDir dir;
    const int w = 24, h = 16, frames = 3;
    RotatingSource source(std::make_unique<RawSource>(writeRaw(dir, w, h, format, frames)),
                          degrees);
    const bool sideways = degrees != 180;
    const int ow = sideways ? h : w, oh = sideways ? w : h;
    ASSERT_EQ(source.info().width, ow);
    ASSERT_EQ(source.info().height, oh);
    const bool packed = isPackedRgb(format);
    const bool colour = format != PixelFormat::Grey && !packed;
    ASSERT_EQ(source.info().format, packed   ? format
                                    : colour ? PixelFormat::Yuv420
                                             : PixelFormat::Grey);

    FrameRef frame;
    int seen = 0;
    while (nextFrame(source, frame)) {
        const int f = seen++;
        ASSERT_EQ(frame->sequence, static_cast<std::uint64_t>(f));
        ASSERT_EQ(frame->timestampNs, f * 33'333'333LL);
        ASSERT_EQ(frame->width, ow);
        if (packed) {
            // Pixels move whole: every byte of the output pixel is the
            // matching byte of the source pixel the turn puts there.
            const Plane& pixels = frame->planes[0];
            const int step = bytesPerPixel(format);
            ASSERT_EQ(frame->planeCount, 1);
            ASSERT_EQ(pixels.pixelStep, step);
            for (int oy = 0; oy < oh; ++oy) {
                for (int ox = 0; ox < ow; ++ox) {
                    const auto [sx, sy] = sourceOf(ox, oy, w, h, degrees);
                    for (int b = 0; b < step; ++b)
                        ASSERT_EQ(pixels.data[oy * pixels.stride + ox * step + b],
                                  packedByteAt(sx, sy, f, b))
                            << "byte " << b << " at " << ox << "," << oy << " of frame " << f;
                }
            }
            continue;
        }
        const Plane& y = frame->luma();
        for (int oy = 0; oy < oh; ++oy) {
            for (int ox = 0; ox < ow; ++ox) {
                const auto [sx, sy] = sourceOf(ox, oy, w, h, degrees);
                ASSERT_EQ(y.data[oy * y.stride + ox], lumaAt(sx, sy, f))
                    << "luma at " << ox << "," << oy << " of frame " << f;
            }
        }
        if (!colour) continue;
        ASSERT_EQ(frame->planeCount, 3);
        for (int cy = 0; cy < oh / 2; ++cy) {
            for (int cx = 0; cx < ow / 2; ++cx) {
                // Chroma of the output's even pixel, taken from the source
                // chroma sample that covers the pixel it shows.
                const auto [sx, sy] = sourceOf(2 * cx, 2 * cy, w, h, degrees);
                const int row = format == PixelFormat::Yuyv ? sy : sy / 2;
                ASSERT_EQ(frame->planes[1].data[cy * frame->planes[1].stride + cx],
                          cbAt(sx / 2, row))
                    << "Cb at " << cx << "," << cy;
                ASSERT_EQ(frame->planes[2].data[cy * frame->planes[2].stride + cx],
                          crAt(sx / 2, row))
                    << "Cr at " << cx << "," << cy;
            }
        }
    }
    EXPECT_EQ(seen, frames);
}

INSTANTIATE_TEST_SUITE_P(
    AllFormats, Turns,
    ::testing::Values(Case{PixelFormat::Grey, 90}, Case{PixelFormat::Grey, 180},
                      Case{PixelFormat::Grey, 270}, Case{PixelFormat::Yuv420, 90},
                      Case{PixelFormat::Yuv420, 180}, Case{PixelFormat::Yuv420, 270},
                      Case{PixelFormat::Nv12, 90}, Case{PixelFormat::Nv12, 270},
                      Case{PixelFormat::Yuyv, 90}, Case{PixelFormat::Yuyv, 180},
                      Case{PixelFormat::Yuyv, 270}, Case{PixelFormat::Rgb24, 90},
                      Case{PixelFormat::Rgb24, 180}, Case{PixelFormat::Bgr24, 270},
                      Case{PixelFormat::Rgb565, 90}, Case{PixelFormat::Rgb565, 270}),
    [](const auto& testCase) {
        return std::string(pixelFormatName(testCase.param.format)) + "_" +
               std::to_string(testCase.param.degrees);
    });

TEST(RotatingSource, FourQuarterTurnsGiveTheOriginalBack) {
    ScratchDir dir;
    const auto file = writeRaw(dir, 20, 12, PixelFormat::Yuv420, 2);
    std::unique_ptr<FrameSource> turned = std::make_unique<RawSource>(file);
    for (int i = 0; i < 4; ++i) turned = std::make_unique<RotatingSource>(std::move(turned), 90);
    RawSource original(file);
    FrameRef a, b;
    int frames = 0;
    while (nextFrame(original, a)) {
        ASSERT_TRUE(nextFrame(*turned, b));
        ASSERT_EQ(b->width, a->width);
        ASSERT_EQ(b->height, a->height);
        for (int p = 0; p < 3; ++p) {
            const int pw = p ? a->width / 2 : a->width, ph = p ? a->height / 2 : a->height;
            for (int y = 0; y < ph; ++y)
                for (int x = 0; x < pw; ++x)
                    ASSERT_EQ(b->planes[p].data[y * b->planes[p].stride + x],
                              a->planes[p].data[y * a->planes[p].stride + x])
                        << "plane " << p << " at " << x << "," << y;
        }
        ++frames;
    }
    EXPECT_EQ(frames, 2);
    EXPECT_FALSE(nextFrame(*turned, b));
}

TEST(RotatingSource, RefusesOtherAnglesAndOddColourPictures) {
    ScratchDir dir;
    const auto odd = writeRaw(dir, 15, 10, PixelFormat::Grey, 1);
    EXPECT_THROW(RotatingSource(std::make_unique<RawSource>(odd), 45), Error);
    EXPECT_NO_THROW(RotatingSource(std::make_unique<RawSource>(odd), 90));  // grey: any size
    ScratchDir other;
    const auto raw = writeRaw(other, 16, 10, PixelFormat::Yuv420, 1);
    try {
        RotatingSource source(std::make_unique<RawSource>(raw), 135);
        FAIL() << "135 degrees accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("expected 0, 90, 180 or 270"), std::string::npos)
            << e.what();
    }
}

TEST(RotatingSource, SaysSoWhenConsumersHoldEveryBuffer) {
    ScratchDir dir;
    RotatingSource source(std::make_unique<RawSource>(writeRaw(dir, 16, 8, PixelFormat::Grey, 5)),
                          90, 2);
    FrameRef first, second, third;
    ASSERT_TRUE(nextFrame(source, first));
    ASSERT_TRUE(nextFrame(source, second));
    try {
        nextFrame(source, third);
        FAIL() << "a third buffer appeared";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("all 2 buffers are still held"), std::string::npos)
            << e.what();
    }
    first.reset();
    EXPECT_TRUE(nextFrame(source, third));  // a released buffer is used again
}

TEST(RotatingSource, AllocatesNothingPerFrame) {
    ScratchDir dir;
    RotatingSource source(std::make_unique<RawSource>(writeRaw(dir, 64, 48, PixelFormat::Yuyv, 12)),
                          270);
    FrameRef frame;
    for (int i = 0; i < 2; ++i) ASSERT_TRUE(nextFrame(source, frame));
    marq::test::startCountingAllocations();
    int frames = 0;
    while (nextFrame(source, frame)) ++frames;
    const long allocations = marq::test::stopCountingAllocations();
    EXPECT_EQ(frames, 10);
    EXPECT_EQ(allocations, 0);
}

// The tracker on a turned recording finds the markers of the upright one,
// at the turned ground-truth corners.
TEST(RotatingSource, TrackerSeesTheTurnedMarkersWhereTheTurnPutsThem) {
    ScratchDir dir;
    synth::SynthOptions options;
    options.width = 320;
    options.height = 240;
    options.frames = 4;
    const auto outputs = synth::recordSynthetic(options, dir / "clip.y4m", {});
    const auto truth = marq::testing::loadGroundTruth(outputs.groundTruth);
    RotatingSource source(std::make_unique<Y4mSource>(outputs.video), 90);
    track::TrackerConfig config;
    auto tracker = track::createTracker(config);

    FrameRef frame;
    int checked = 0;
    for (const auto& truthFrame : truth.frames) {
        ASSERT_TRUE(nextFrame(source, frame));
        const Plane& y = frame->luma();
        const auto detections =
            tracker->detect({y.data, frame->width, frame->height, y.stride, y.pixelStep});
        for (const auto& marker : truthFrame.markers) {
            if (!marker.fullyVisible) continue;
            const track::Detection* found = nullptr;
            for (const auto& d : detections)
                if (d.id == marker.id) found = &d;
            ASSERT_NE(found, nullptr) << "marker " << marker.id << " of frame " << truthFrame.frame;
            // Turned 90 degrees clockwise, the source point (x, y) lands at
            // (h - 1 - y, x) (pixel centres on integers). Corners keep their
            // order: it follows the marker, not the picture.
            double worst = 0;
            for (int c = 0; c < 4; ++c) {
                const double tx = options.height - 1 - marker.corners[c][1];
                const double ty = marker.corners[c][0];
                worst = std::max(
                    worst, std::hypot(found->corners[c].x() - tx, found->corners[c].y() - ty));
            }
            EXPECT_LT(worst, 1.0) << "marker " << marker.id << " of frame " << truthFrame.frame;
            ++checked;
        }
    }
    EXPECT_GT(checked, 4);
}

}  // namespace
}  // namespace marq::capture
