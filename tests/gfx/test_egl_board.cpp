// The egl-kms backend drawing the camera's own buffers: run on the emulated
// board by hil/scenarios/kms-egl.sh with MARQ_TEST_DRM_DEVICE naming vkms's
// card and MARQ_TEST_V4L2_DEVICE a vivid capture node. vivid's buffers are
// exported as dma-bufs (VIDIOC_EXPBUF); where the display's EGL offers
// EGL_EXT_image_dma_buf_import every frame must be drawn from an imported
// buffer (NV12, I420: the Y plane, their chroma uploaded beside it), else
// uploaded, and either way the picture must equal the software backend's
// drawing of the same frame: in colour for the YUV and RGB formats (the
// shader repeats the CPU's integer BT.601 exactly in highp float), grey for
// grey.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>

#include "egl/egl_compositor.h"
#include "golden_support.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/capture/v4l2_source.h"
#include "marq/gfx/compositor.h"

namespace marq::gfx {
namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kFrames = 6;

class EglBoard : public ::testing::TestWithParam<capture::PixelFormat> {};

TEST_P(EglBoard, CameraBuffersDrawnAsTheSoftwareBackendDrawsThem) {
    const char* card = std::getenv("MARQ_TEST_DRM_DEVICE");
    const char* camera = std::getenv("MARQ_TEST_V4L2_DEVICE");
    if (card == nullptr || camera == nullptr) {
        GTEST_SKIP() << "MARQ_TEST_DRM_DEVICE and MARQ_TEST_V4L2_DEVICE are not set (run on the "
                        "emulated board: hil/run kms-egl)";
    }
    setLogLevel(LogLevel::Info);  // the path taken and each import go to the log
    const std::string format(capture::pixelFormatName(GetParam()));
    capture::V4l2Config v4l2;
    v4l2.device = camera;
    v4l2.width = kWidth;
    v4l2.height = kHeight;
    v4l2.formats = {GetParam()};
    v4l2.exportDmabuf = true;
    std::unique_ptr<capture::V4l2Source> source;
    try {
        source = std::make_unique<capture::V4l2Source>(v4l2);
    } catch (const Error& e) {
        GTEST_SKIP() << camera << " does not offer " << format << ": " << e.what();
    }
    const capture::StreamInfo& info = source->info();
    CompositorConfig config;
    config.backend = "egl-kms";
    config.width = info.width;
    config.height = info.height;
    config.device = card;
    std::unique_ptr<GlesCompositor> gles = createEglKmsCompositor(config);
    config.backend = "software";
    std::unique_ptr<Compositor> reference = createCompositor(config);

    capture::FrameRef frame;
    long identical = 0, total = 0, coloured = 0;
    int worst = 0;
    bool everyFrameHasDmabuf = true;
    for (int i = 0; i < kFrames; ++i) {
        ASSERT_TRUE(nextFrame(*source, frame));
        everyFrameHasDmabuf = everyFrameHasDmabuf && frame->luma().dmabufFd >= 0;
        gles->drawVideo(*frame);
        reference->drawVideo(*frame);
        const FramebufferView drawn = gles->finish();
        const FramebufferView expected = reference->finish();
        for (int y = 0; y < drawn.height; ++y) {
            for (int x = 0; x < drawn.width; ++x) {
                const int d = test::channelDiff(drawn.at(x, y), expected.at(x, y));
                const Xrgb p = expected.at(x, y);
                coloured += ((p >> 16) & 0xFF) != (p & 0xFF) || ((p >> 8) & 0xFF) != (p & 0xFF);
                identical += d == 0;
                worst = std::max(worst, d);
                ++total;
            }
        }
    }
    EXPECT_TRUE(everyFrameHasDmabuf) << "the V4L2 source exported no dma-buf";
    const GlesVideoCounters counters = gles->videoCounters();
    const double percent = 100.0 * static_cast<double>(identical) / static_cast<double>(total);
    std::cout << "video " << format << " " << info.width << "x" << info.height << ": "
              << counters.imported << " of " << kFrames << " frames imported, " << counters.uploaded
              << " uploaded (import " << (counters.importOffered ? "offered" : "not offered")
              << "); " << percent
              << " % of pixels identical to the software backend, largest difference " << worst
              << ", " << coloured << " coloured pixels\n";
    EXPECT_EQ(counters.imported + counters.uploaded, static_cast<std::uint64_t>(kFrames));
    if (counters.importOffered) {
        EXPECT_EQ(counters.imported, static_cast<std::uint64_t>(kFrames))
            << "the display offers dma-buf import but frames were uploaded";
    }
    EXPECT_EQ(worst, 0) << "the GL picture differs from the software backend's";
    // vivid's default test pattern is colour bars: a grey picture from a
    // colour format means the chroma was lost on both paths.
    if (GetParam() == capture::PixelFormat::Grey) {
        EXPECT_EQ(coloured, 0);
    } else {
        EXPECT_GT(coloured, total / 4) << "the " << format << " video was drawn without colour";
    }
}

INSTANTIATE_TEST_SUITE_P(Formats, EglBoard,
                         ::testing::Values(capture::PixelFormat::Grey, capture::PixelFormat::Nv12,
                                           capture::PixelFormat::Yuyv, capture::PixelFormat::Yuv420,
                                           capture::PixelFormat::Rgb24),
                         [](const auto& param) {
                             return std::string(capture::pixelFormatName(param.param));
                         });

}  // namespace
}  // namespace marq::gfx
