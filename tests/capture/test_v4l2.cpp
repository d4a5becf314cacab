// The V4L2 source's host-testable parts: mode selection and its errors on
// things that are not cameras. Streaming from a real driver (vivid) is
// tested on the emulated board (hil/).

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <cstdint>
#include <vector>

#include "marq/base/error.h"
#include "marq/capture/mode_selection.h"
#include "marq/capture/v4l2_source.h"

namespace {

using marq::capture::FrameSize;
using marq::capture::selectMode;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(ModeSelection, PrefersExactThenSameAspectThenLeastCropThenLargest) {
    const std::vector<FrameSize> modes{
        {320, 240}, {1280, 720}, {1920, 1080}, {640, 480}, {2592, 1944}};
    EXPECT_EQ(selectMode(modes, {640, 480}), (FrameSize{640, 480}));
    EXPECT_EQ(selectMode(modes, {960, 540}), (FrameSize{1280, 720}))
        << "same 16:9, smallest that covers";
    EXPECT_EQ(selectMode(modes, {800, 600}), (FrameSize{2592, 1944})) << "4:3 covering beats 16:9";
    EXPECT_EQ(selectMode(modes, {1000, 1000}), (FrameSize{1920, 1080})) << "smallest that covers";
    EXPECT_EQ(selectMode(modes, {4000, 3000}), (FrameSize{2592, 1944}))
        << "none covers: the largest";
    const std::vector<FrameSize> wide{{1920, 1080}, {1280, 720}};
    EXPECT_EQ(selectMode(wide, {640, 480}), (FrameSize{1280, 720})) << "least cropping";
    EXPECT_FALSE(selectMode(std::vector<FrameSize>{}, {640, 480}));
}

// Format negotiation: the configured preference order (by default planar
// luminance first, packed RGB last) against what VIDIOC_ENUM_FMT lists.
TEST(V4l2FormatNegotiation, PicksRgbOnlyWhenNothingReadInPlaceIsOffered) {
    using marq::capture::chooseV4l2Format;
    using marq::capture::PixelFormat;
    using marq::capture::V4l2FormatChoice;
    const std::vector<PixelFormat> defaults = marq::capture::V4l2Config{}.formats;
    auto choose = [&](std::vector<std::uint32_t> offered) {
        return chooseV4l2Format(defaults, offered);
    };
    EXPECT_EQ(choose({V4L2_PIX_FMT_RGB24}),
              (V4l2FormatChoice{PixelFormat::Rgb24, V4L2_PIX_FMT_RGB24}));
    EXPECT_EQ(choose({V4L2_PIX_FMT_RGB565}),
              (V4l2FormatChoice{PixelFormat::Rgb565, V4L2_PIX_FMT_RGB565}));
    EXPECT_EQ(choose({V4L2_PIX_FMT_BGR24, V4L2_PIX_FMT_RGB565}),
              (V4l2FormatChoice{PixelFormat::Bgr24, V4L2_PIX_FMT_BGR24}));
    // vivid offers RGB and YUV: the YUV/grey formats still win.
    EXPECT_EQ(choose({V4L2_PIX_FMT_RGB24, V4L2_PIX_FMT_RGB565, V4L2_PIX_FMT_YUYV}),
              (V4l2FormatChoice{PixelFormat::Yuyv, V4L2_PIX_FMT_YUYV}));
    EXPECT_EQ(choose({V4L2_PIX_FMT_RGB24, V4L2_PIX_FMT_NV12M, V4L2_PIX_FMT_GREY}),
              (V4l2FormatChoice{PixelFormat::Grey, V4L2_PIX_FMT_GREY}));
    // Big-endian RGB565 and 32-bit RGB are not formats marq reads.
    EXPECT_FALSE(choose({V4L2_PIX_FMT_RGB565X, V4L2_PIX_FMT_XRGB32}));
    // A configured order is taken as given.
    const std::vector<PixelFormat> rgbFirst{PixelFormat::Rgb565, PixelFormat::Yuyv};
    const std::vector<std::uint32_t> both{V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_RGB565};
    EXPECT_EQ(chooseV4l2Format(rgbFirst, both)->format, PixelFormat::Rgb565);
}

TEST(PixelFormats, NamesRoundTripAndUnknownNamesListTheKnownOnes) {
    using marq::capture::PixelFormat;
    for (PixelFormat format : marq::capture::kAllPixelFormats)
        EXPECT_EQ(marq::capture::parsePixelFormat(marq::capture::pixelFormatName(format)), format);
    EXPECT_EQ(marq::capture::parsePixelFormat("rgb565"), PixelFormat::Rgb565);
    EXPECT_THAT([] { marq::capture::parsePixelFormat("rgb32"); },
                ThrowsMessage<marq::Error>(HasSubstr(
                    "unknown pixel format 'rgb32' (known: grey, yuv420, nv12, yuyv, rgb24, "
                    "bgr24, rgb565)")));
    EXPECT_TRUE(marq::capture::isPackedRgb(PixelFormat::Bgr24));
    EXPECT_FALSE(marq::capture::isPackedRgb(PixelFormat::Yuyv));
    EXPECT_EQ(marq::capture::bytesPerPixel(PixelFormat::Rgb24), 3);
    EXPECT_EQ(marq::capture::bytesPerPixel(PixelFormat::Rgb565), 2);
}

TEST(V4l2Source, MissingDeviceIsAClearError) {
    marq::capture::V4l2Config config;
    config.device = "/dev/marq-no-such-camera";
    EXPECT_THAT([&] { marq::capture::V4l2Source source(config); },
                ThrowsMessage<marq::Error>(HasSubstr("cannot open /dev/marq-no-such-camera")));
}

TEST(V4l2Source, SomethingThatIsNotACameraIsRefused) {
    marq::capture::V4l2Config config;
    config.device = "/dev/null";
    EXPECT_THAT([&] { marq::capture::V4l2Source source(config); },
                ThrowsMessage<marq::Error>(HasSubstr("/dev/null: not a V4L2 device")));
}

TEST(V4l2Source, ImpossibleBufferCountsAreRefused) {
    marq::capture::V4l2Config config;
    config.buffers = 1;
    EXPECT_THAT([&] { marq::capture::V4l2Source source(config); },
                ThrowsMessage<marq::Error>(HasSubstr("buffers must be 2..32")));
}

}  // namespace

#ifdef MARQ_WITH_LIBCAMERA
#include "marq/capture/libcamera_source.h"

// This machine has no camera libcamera can see (vimc is tested on the board):
// opening one is a clear error that names libcamera and what is missing.
TEST(LibcameraSource, NoCameraIsAClearError) {
    if (!marq::capture::LibcameraSource::listCameras().empty())
        GTEST_SKIP() << "a camera is present; the board scenario capture-libcamera streams it";
    marq::capture::LibcameraConfig config;
    EXPECT_THAT([&] { marq::capture::LibcameraSource source(config); },
                ThrowsMessage<marq::Error>(HasSubstr("libcamera: no cameras")));
}

TEST(LibcameraSource, ImpossibleSettingsAreRefusedBeforeTouchingACamera) {
    marq::capture::LibcameraConfig config;
    config.rotationDegrees = 90;
    EXPECT_THAT([&] { marq::capture::LibcameraSource source(config); },
                ThrowsMessage<marq::Error>(HasSubstr("rotation 90 is not possible")));
    config.rotationDegrees = 0;
    config.buffers = 1;
    EXPECT_THAT([&] { marq::capture::LibcameraSource source(config); },
                ThrowsMessage<marq::Error>(HasSubstr("buffers must be 2..32")));
}
#endif
