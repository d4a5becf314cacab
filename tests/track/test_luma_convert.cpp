// Packed RGB to luminance: exact BT.601 luma on every colour, no allocation
// per frame, and the same markers found as on the grey picture.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "marq/base/error.h"
#include "marq/synth/board.h"
#include "marq/synth/camera_path.h"
#include "marq/track/luma_convert.h"
#include "marq/track/tracker.h"
#include "support/alloc_counter.h"

namespace {

using marq::track::LumaConverter;
using marq::track::PackedRgb;

/// The reference: round(0.299 R + 0.587 G + 0.114 B), halves up, exactly.
int bt601(int r, int g, int b) { return (299 * r + 587 * g + 114 * b + 500) / 1000; }

TEST(LumaConvert, Rgb24AndBgr24AreExactOnEveryColour) {
    LumaConverter converter;
    // 2^24 colours as 256 pictures of 4096 x 16 (R, G, B = picture, row, column
    // mixed), with row padding so the stride is honoured.
    const int width = 4096, height = 16, stride = width * 3 + 5;
    std::vector<std::uint8_t> rgb(static_cast<std::size_t>(stride) * height, 0xee);
    std::vector<std::uint8_t> bgr(rgb.size(), 0xee);
    long mismatches = 0;
    for (int r = 0; r < 256; ++r) {
        for (int row = 0; row < height; ++row) {
            for (int x = 0; x < width; ++x) {
                const int g = row * 16 + x / 256, b = x % 256;
                std::uint8_t* p = &rgb[static_cast<std::size_t>(row) * stride + 3 * x];
                p[0] = static_cast<std::uint8_t>(r);
                p[1] = static_cast<std::uint8_t>(g);
                p[2] = static_cast<std::uint8_t>(b);
                std::uint8_t* q = &bgr[static_cast<std::size_t>(row) * stride + 3 * x];
                q[0] = p[2];
                q[1] = p[1];
                q[2] = p[0];
            }
        }
        for (PackedRgb format : {PackedRgb::Rgb24, PackedRgb::Bgr24}) {
            const auto& pixels = format == PackedRgb::Rgb24 ? rgb : bgr;
            const marq::track::LumaView y =
                converter.convert({pixels.data(), width, height, stride, format});
            ASSERT_EQ(y.width, width);
            ASSERT_EQ(y.height, height);
            ASSERT_EQ(y.pixelStep, 1);
            for (int row = 0; row < height; ++row) {
                for (int x = 0; x < width; ++x) {
                    const int g = row * 16 + x / 256, b = x % 256;
                    if (y.at(x, row) != bt601(r, g, b)) ++mismatches;
                }
            }
        }
    }
    EXPECT_EQ(mismatches, 0);
}

TEST(LumaConvert, Rgb565IsExactOnEveryWord) {
    LumaConverter converter;
    std::vector<std::uint8_t> words(2 * 65536);
    for (int w = 0; w < 65536; ++w) {
        words[2 * w] = static_cast<std::uint8_t>(w & 0xff);  // little endian
        words[2 * w + 1] = static_cast<std::uint8_t>(w >> 8);
    }
    const marq::track::LumaView y =
        converter.convert({words.data(), 256, 256, 512, PackedRgb::Rgb565});
    int mismatches = 0;
    for (int w = 0; w < 65536; ++w) {
        const int r5 = w >> 11, g6 = (w >> 5) & 63, b5 = w & 31;
        const int r = (r5 << 3) | (r5 >> 2), g = (g6 << 2) | (g6 >> 4), b = (b5 << 3) | (b5 >> 2);
        if (y.at(w % 256, w / 256) != bt601(r, g, b)) ++mismatches;
    }
    EXPECT_EQ(mismatches, 0);
    EXPECT_EQ(y.at(255, 255), 255);  // 0xffff is white
    EXPECT_EQ(y.at(0, 0), 0);
}

TEST(LumaConvert, RejectsViewsItCannotRead) {
    LumaConverter converter;
    std::vector<std::uint8_t> pixels(64 * 3);
    EXPECT_THROW(converter.convert({nullptr, 8, 8, 24, PackedRgb::Rgb24}), marq::Error);
    EXPECT_THROW(converter.convert({pixels.data(), 8, 8, 23, PackedRgb::Rgb24}), marq::Error);
    EXPECT_THROW(converter.convert({pixels.data(), 8, 8, 15, PackedRgb::Rgb565}), marq::Error);
    EXPECT_THROW(converter.convert({pixels.data(), 0, 8, 24, PackedRgb::Rgb24}), marq::Error);
}

/// A rendered board (grey), and colour versions of it.
struct ColourScene {
    std::vector<std::uint8_t> grey, rgb24, rgb565;
    marq::CameraModel camera{640, 480, 600, 600, 319.5, 239.5, {}};

    ColourScene() {
        std::vector<int> ids;
        for (int i = 0; i < 6; ++i) ids.push_back(5 * i + 2);
        const auto layout = marq::synth::gridBoardLayout(0.05, ids, 3);
        const marq::synth::BoardTexture texture(layout);
        marq::synth::Effects effects;
        effects.noiseSigma = 2;
        std::vector<float> scratch;
        const marq::Pose view =
            marq::synth::lookAt(marq::Vec3(0.08, -0.12, 0.42), marq::Vec3(0, 0, 0), 0.3);
        marq::synth::renderBoardView(texture, camera, view, 2, effects, 3, scratch, grey);
        // Warm light: the channels differ, the pattern is the same.
        for (std::size_t i = 0; i < grey.size(); ++i) {
            const int v = grey[i];
            const int x = static_cast<int>(i % 640);
            const auto r = static_cast<std::uint8_t>(std::min(255, v + 25));
            const auto g = static_cast<std::uint8_t>(v * 9 / 10);
            const auto b = static_cast<std::uint8_t>(v * (5 + x / 320) / 8);
            rgb24.insert(rgb24.end(), {r, g, b});
            const int word = ((r >> 3) << 11) | ((g >> 2) << 5) | (b >> 3);
            rgb565.push_back(static_cast<std::uint8_t>(word & 0xff));
            rgb565.push_back(static_cast<std::uint8_t>(word >> 8));
        }
    }
};

TEST(LumaConvert, TrackerFindsTheSameMarkersInColourAsInGrey) {
    const ColourScene scene;
    marq::track::TrackerConfig config;
    auto tracker = marq::track::createTracker(config);
    std::vector<marq::track::Detection> grey;
    for (const auto& d : tracker->detect({scene.grey.data(), 640, 480, 640, 1})) grey.push_back(d);
    ASSERT_EQ(grey.size(), 6u);

    LumaConverter converter;
    struct Case {
        PackedRgb format;
        const std::vector<std::uint8_t>* pixels;
        int stride;
        double cornerTolerancePx;  // RGB565 quantises the channels to 5/6 bits
    };
    for (const Case& c : {Case{PackedRgb::Rgb24, &scene.rgb24, 640 * 3, 0.1},
                          Case{PackedRgb::Rgb565, &scene.rgb565, 640 * 2, 0.25}}) {
        const auto found =
            tracker->detect(converter.convert({c.pixels->data(), 640, 480, c.stride, c.format}));
        ASSERT_EQ(found.size(), grey.size());
        double worst = 0;
        for (std::size_t i = 0; i < found.size(); ++i) {
            EXPECT_EQ(found[i].id, grey[i].id);
            for (int k = 0; k < 4; ++k)
                worst = std::max(worst, (found[i].corners[k] - grey[i].corners[k]).norm());
        }
        EXPECT_LT(worst, c.cornerTolerancePx);
        std::printf("%s: %zu markers, corners within %.3f px of the grey picture's\n",
                    c.format == PackedRgb::Rgb24 ? "RGB24" : "RGB565", found.size(), worst);
    }
}

TEST(LumaConvert, AllocatesNothingPerFrameAfterTheFirst) {
    const ColourScene scene;
    LumaConverter converter;
    converter.convert({scene.rgb24.data(), 640, 480, 640 * 3, PackedRgb::Rgb24});
    marq::test::startCountingAllocations();
    int sum = 0;
    for (int i = 0; i < 10; ++i) {
        sum +=
            converter.convert({scene.rgb24.data(), 640, 480, 640 * 3, PackedRgb::Rgb24}).at(5, 5);
        sum +=
            converter.convert({scene.rgb565.data(), 640, 480, 640 * 2, PackedRgb::Rgb565}).at(5, 5);
        // A smaller frame reuses the plane too.
        sum +=
            converter.convert({scene.rgb24.data(), 320, 240, 640 * 3, PackedRgb::Rgb24}).at(5, 5);
    }
    EXPECT_EQ(marq::test::stopCountingAllocations(), 0);
    EXPECT_GT(sum, 0);
}

}  // namespace
