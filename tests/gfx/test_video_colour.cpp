// The video background in colour on the CPU (paint/video.cpp, the
// software and kms backends): BT.601 limited range for NV12, I420 and YUYV,
// packed RGB as it is, grey as grey; against the real-valued matrix, hand
// computed values, odd sizes and padded strides; no allocation per frame.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "colour_frames.h"
#include "marq/base/error.h"
#include "marq/gfx/compositor.h"
#include "paint/video.h"
#include "support/alloc_counter.h"

namespace marq::gfx {
namespace {

using capture::PixelFormat;

int channel(Xrgb pixel, int shift) { return static_cast<int>((pixel >> shift) & 0xFF); }

/// BT.601 limited range with real coefficients (Kr = 0.299, Kb = 0.114),
/// rounded to the nearest byte and clamped.
std::array<int, 3> realBt601(int y, int cb, int cr) {
    constexpr double kKr = 0.299, kKb = 0.114, kKg = 1 - kKr - kKb;
    const double luma = 255.0 / 219.0 * (y - 16);
    const double chroma = 255.0 / 112.0;
    const double r = luma + chroma * (1 - kKr) * (cr - 128);
    const double g = luma - chroma * (1 - kKb) * kKb / kKg * (cb - 128) -
                     chroma * (1 - kKr) * kKr / kKg * (cr - 128);
    const double b = luma + chroma * (1 - kKb) * (cb - 128);
    const auto byte = [](double v) {
        return static_cast<int>(std::lround(std::clamp(v, 0.0, 255.0)));
    };
    return {byte(r), byte(g), byte(b)};
}

TEST(VideoColour, Q13MatrixIsWithinOneOfTheRealBt601ForEveryInput) {
    long exact = 0, total = 0;
    int worst = 0;
    for (int y = 0; y < 256; ++y) {
        for (int cb = 0; cb < 256; ++cb) {
            for (int cr = 0; cr < 256; ++cr) {
                const Xrgb got = raster::ycbcrToXrgb(y, cb, cr);
                const std::array<int, 3> want = realBt601(y, cb, cr);
                int d = 0;
                for (int c = 0; c < 3; ++c) {
                    d = std::max(
                        d, std::abs(channel(got, 16 - 8 * c) - want[static_cast<std::size_t>(c)]));
                }
                worst = std::max(worst, d);
                exact += d == 0;
                ++total;
            }
        }
    }
    std::cout << "Q13 BT.601: " << exact << " of " << total
              << " inputs exactly the real matrix rounded, worst " << worst << "\n";
    EXPECT_LE(worst, 1);
    EXPECT_GE(exact, total * 99 / 100);
}

// Worked by hand from the matrix in paint/video.h, e.g. limited-range red
// (81, 90, 240): R = 1.164384 * 65 + 1.596027 * 112 = 254.44 -> 254,
// G = 75.685 + 0.391762 * 38 - 0.812968 * 112 = -0.48 -> 0,
// B = 75.685 - 2.017232 * 38 = -0.97 -> 0.
TEST(VideoColour, HandComputedBt601Values) {
    struct Case {
        int y, cb, cr;
        Xrgb expected;
    };
    const Case cases[] = {
        {235, 128, 128, rgb(255, 255, 255)},  // limited-range white
        {16, 128, 128, rgb(0, 0, 0)},         // limited-range black
        {81, 90, 240, rgb(254, 0, 0)},        // 8-bit red
        {180, 128, 128, rgb(191, 191, 191)},  // the 75 % bars
        {162, 44, 142, rgb(192, 192, 1)},    {131, 156, 44, rgb(0, 191, 190)},
        {112, 72, 58, rgb(0, 191, 0)},       {84, 184, 198, rgb(191, 0, 192)},
        {65, 100, 212, rgb(191, 0, 1)},      {35, 212, 114, rgb(0, 1, 192)},
        {0, 0, 0, rgb(0, 136, 0)},  // outside the range: clamped per channel
        {255, 255, 255, rgb(255, 125, 255)}, {200, 60, 30, rgb(58, 255, 77)},
        {50, 200, 170, rgb(107, 0, 185)},
    };
    for (const Case& c : cases) {
        EXPECT_EQ(raster::ycbcrToXrgb(c.y, c.cb, c.cr), c.expected)
            << "Y " << c.y << " Cb " << c.cb << " Cr " << c.cr;
    }
    // RGB565: round(v * 255 / 31) and round(v * 255 / 63).
    EXPECT_EQ(raster::rgb565ToXrgb(0xF800), rgb(255, 0, 0));
    EXPECT_EQ(raster::rgb565ToXrgb(0x07E0), rgb(0, 255, 0));
    EXPECT_EQ(raster::rgb565ToXrgb(0x001F), rgb(0, 0, 255));
    EXPECT_EQ(raster::rgb565ToXrgb(0x8410), rgb(132, 130, 132));  // 16, 32, 16
    EXPECT_EQ(raster::rgb565ToXrgb(0x0821), rgb(8, 4, 8));        // 1, 1, 1
}

/// The 75 % bars as drawn: from the BT.601 YUV formats, from packed RGB24,
/// and from RGB565 (191 -> 23 of 31 -> 189, 47 of 63 -> 190).
constexpr std::array<Xrgb, 8> kBarsFromYuv = {
    rgb(191, 191, 191), rgb(192, 192, 1), rgb(0, 191, 190), rgb(0, 191, 0),
    rgb(191, 0, 192),   rgb(191, 0, 1),   rgb(0, 1, 192),   rgb(0, 0, 0)};
constexpr std::array<Xrgb, 8> kBarsFromRgb565 = {
    rgb(189, 190, 189), rgb(189, 190, 0), rgb(0, 190, 189), rgb(0, 190, 0),
    rgb(189, 0, 189),   rgb(189, 0, 0),   rgb(0, 0, 189),   rgb(0, 0, 0)};

/// What pixel (x, y) of `frame` must be, from its bytes and the per-pixel
/// formulas (not the vector loops under test).
Xrgb expectedPixel(const test::ColourFrame& frame, PixelFormat format, int x, int y) {
    const std::array<int, 3> s = frame.samples(x, y);
    switch (format) {
        case PixelFormat::Grey: return Xrgb{static_cast<std::uint8_t>(s[0])} * 0x010101U;
        case PixelFormat::Nv12:
        case PixelFormat::Yuv420:
        case PixelFormat::Yuyv: return raster::ycbcrToXrgb(s[0], s[1], s[2]);
        case PixelFormat::Rgb24:
        case PixelFormat::Bgr24:
            return rgb(static_cast<std::uint8_t>(s[0]), static_cast<std::uint8_t>(s[1]),
                       static_cast<std::uint8_t>(s[2]));
        case PixelFormat::Rgb565: {
            const auto expand = [](int v, int max) {
                return static_cast<std::uint8_t>((v * 255 * 2 + max) / (2 * max));
            };
            return rgb(expand(s[0], 31), expand(s[1], 63), expand(s[2], 31));
        }
    }
    return 0;
}

std::unique_ptr<Compositor> software(int width, int height) {
    CompositorConfig config;
    config.width = width;
    config.height = height;
    return createCompositor(config);
}

struct Shape {
    int width, height, padding;
};

class VideoFormats : public ::testing::TestWithParam<PixelFormat> {};

// Odd and even sizes (the vector loops' bodies and their odd column and
// row), padded strides whose padding (0xEE) must never show.
TEST_P(VideoFormats, EveryPixelFromItsOwnSamples) {
    const PixelFormat format = GetParam();
    for (const Shape shape : {Shape{7, 5, 3}, Shape{64, 4, 0}, Shape{101, 9, 13}, Shape{2, 1, 0},
                              Shape{1, 1, 5}, Shape{333, 3, 1}}) {
        SCOPED_TRACE(std::to_string(shape.width) + "x" + std::to_string(shape.height) +
                     " padding " + std::to_string(shape.padding));
        const test::ColourFrame video(format, shape.width, shape.height, shape.padding);
        auto compositor = software(shape.width, shape.height);
        compositor->drawVideo(video.frame());
        const FramebufferView picture = compositor->finish();
        long wrong = 0;
        for (int y = 0; y < shape.height; ++y) {
            for (int x = 0; x < shape.width; ++x) {
                const Xrgb want = expectedPixel(video, format, x, y);
                if (picture.at(x, y) != want && ++wrong <= 3) {
                    ADD_FAILURE() << "pixel " << x << "," << y << ": " << std::hex
                                  << picture.at(x, y) << ", expected " << want;
                }
            }
        }
        EXPECT_EQ(wrong, 0);
    }
}

// The bars' hand-computed colours (HandComputedBt601Values) where a
// pixel's chroma sample lies inside its bar; grey shows the bars' Y.
TEST_P(VideoFormats, BarsComeOutAsComputedByHand) {
    const PixelFormat format = GetParam();
    constexpr int kWidth = 160, kHeight = 120;
    const test::ColourFrame video(format, kWidth, kHeight, 8);
    auto compositor = software(kWidth, kHeight);
    compositor->drawVideo(video.frame());
    const FramebufferView picture = compositor->finish();
    int checked = 0;
    for (int y = 0; y < kHeight / 2; ++y) {
        for (int x = 0; x < kWidth; ++x) {
            const int bar = x * 8 / kWidth;
            if ((x & ~1) * 8 / kWidth != bar) continue;
            Xrgb want = kBarsFromYuv[static_cast<std::size_t>(bar)];
            if (format == PixelFormat::Grey) {
                want = Xrgb{test::kBarsYCbCr[static_cast<std::size_t>(bar)][0]} * 0x010101U;
            } else if (capture::isPackedRgb(format)) {
                const auto& b = test::kBarsRgb[static_cast<std::size_t>(bar)];
                want = format == PixelFormat::Rgb565
                           ? kBarsFromRgb565[static_cast<std::size_t>(bar)]
                           : rgb(b[0], b[1], b[2]);
            }
            ASSERT_EQ(picture.at(x, y), want) << "bar " << bar << " at " << x << "," << y;
            ++checked;
        }
    }
    EXPECT_EQ(checked, kWidth * kHeight / 2);
}

INSTANTIATE_TEST_SUITE_P(All, VideoFormats, ::testing::ValuesIn(capture::kAllPixelFormats),
                         [](const auto& param) {
                             return std::string(capture::pixelFormatName(param.param));
                         });

TEST(VideoColour, LumaAsGrayStaysAvailable) {
    const test::ColourFrame video(PixelFormat::Nv12, 33, 7, 4);
    MemoryFramebuffer target(33, 7);
    raster::drawLumaAsGray(target.view(), video.frame());
    for (int y = 0; y < 7; ++y) {
        for (int x = 0; x < 33; ++x) {
            ASSERT_EQ(target.view().at(x, y),
                      Xrgb{static_cast<std::uint8_t>(video.samples(x, y)[0])} * 0x010101U);
        }
    }
    // Packed RGB has no luminance plane to draw.
    const test::ColourFrame packed(PixelFormat::Rgb24, 33, 7, 0);
    EXPECT_THROW(raster::drawLumaAsGray(target.view(), packed.frame()), Error);
}

std::string errorOf(const capture::Frame& frame, int width, int height) {
    auto compositor = software(width, height);
    try {
        compositor->drawVideo(frame);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(VideoColour, MissingPlanesAndShortStridesAreErrors) {
    const test::ColourFrame nv12(PixelFormat::Nv12, 16, 8, 0);
    capture::Frame frame = nv12.frame();
    frame.sequence = 12;
    frame.planes[1] = {};
    EXPECT_EQ(errorOf(frame, 16, 8), "video frame 12 (nv12) has no CbCr plane (planes[1])");

    const test::ColourFrame i420(PixelFormat::Yuv420, 15, 8, 0);
    frame = i420.frame();
    frame.planes[2].stride = 7;
    EXPECT_EQ(errorOf(frame, 15, 8),
              "video frame 0 (yuv420): the Cr plane's stride (7) is below the 8 bytes of a row of "
              "width 15");

    // An odd width needs its last pixel pair whole.
    const test::ColourFrame yuyv(PixelFormat::Yuyv, 7, 2, 0);
    frame = yuyv.frame();
    frame.planes[0].stride = 14;
    EXPECT_EQ(errorOf(frame, 7, 2),
              "video frame 0 (yuyv): the YUYV plane's stride (14) is below the 16 bytes of a row "
              "of width 7");
    frame = yuyv.frame();
    frame.planes[0].pixelStep = 1;
    EXPECT_EQ(errorOf(frame, 7, 2),
              "video frame 0 (yuyv): planes[0] has a pixel step of 1, the format's is 2");

    const test::ColourFrame rgb24(PixelFormat::Rgb24, 10, 2, 0);
    frame = rgb24.frame();
    frame.planes[0].stride = 29;
    EXPECT_EQ(errorOf(frame, 10, 2),
              "video frame 0 (rgb24): the packed RGB plane's stride (29) is below the 30 bytes of "
              "a row of width 10");
    EXPECT_EQ(errorOf(rgb24.frame(), 12, 2), "video is 10x2, compositor is 12x2");
}

TEST(VideoColour, ColourFramesDoNotAllocate) {
    constexpr int kWidth = 320, kHeight = 240;
    auto compositor = software(kWidth, kHeight);
    std::vector<test::ColourFrame> videos;
    for (const PixelFormat format : capture::kAllPixelFormats) {
        videos.emplace_back(format, kWidth, kHeight, 16);
    }
    std::vector<capture::Frame> frames;
    for (const auto& video : videos) frames.push_back(video.frame());
    for (const auto& frame : frames) compositor->drawVideo(frame);  // first frames
    marq::test::startCountingAllocations();
    for (int i = 0; i < 40; ++i) {
        for (const auto& frame : frames) {
            compositor->drawVideo(frame);
            (void)compositor->finish();
        }
    }
    const long allocations = marq::test::stopCountingAllocations();
    EXPECT_EQ(allocations, 0) << "over " << 40 * frames.size() << " frames";
}

}  // namespace
}  // namespace marq::gfx
