// The EGL backend's choice between importing the capture buffer's dma-buf
// and uploading the frame, on the host's headless EGL (llvmpipe). Import on
// a real display with a real camera buffer is checked on the emulated board
// (tests/gfx/test_egl_board.cpp, hil/run kms-egl).
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "colour_frames.h"
#include "egl/dmabuf_import.h"
#include "egl/egl_compositor.h"
#include "egl/headless_egl.h"
#include "golden_support.h"
#include "marq/base/error.h"
#include "marq/gfx/compositor.h"

namespace marq::gfx {
namespace {

constexpr int kWidth = 96;
constexpr int kHeight = 64;

// The reason the headless EGL backend cannot run here, or empty.
std::string eglUnavailable() {
    std::string reason;
    test::makeEglOrSayWhy(
        [](const std::string& backend) {
            CompositorConfig config;
            config.backend = backend;
            config.width = kWidth;
            config.height = kHeight;
            return createCompositor(config);
        },
        reason);
    return reason;
}

/// A grey frame whose plane names an fd that is not a dma-buf (a memfd
/// holding the same bytes): import must not take it, the frame is uploaded.
struct FdFrame {
    FdFrame() : luma(static_cast<std::size_t>(kWidth) * kHeight) {
        for (int y = 0; y < kHeight; ++y) {
            for (int x = 0; x < kWidth; ++x) {
                luma[static_cast<std::size_t>(y) * kWidth + x] =
                    static_cast<std::uint8_t>(3 * x + 5 * y);
            }
        }
        fd = memfd_create("marq-test-luma", MFD_CLOEXEC);
        if (fd >= 0 && write(fd, luma.data(), luma.size()) != static_cast<ssize_t>(luma.size())) {
            close(fd);
            fd = -1;
        }
    }
    ~FdFrame() {
        if (fd >= 0) close(fd);
    }
    FdFrame(const FdFrame&) = delete;
    FdFrame& operator=(const FdFrame&) = delete;

    capture::Frame frame(bool withFd) const {
        capture::Frame f;
        f.width = kWidth;
        f.height = kHeight;
        f.format = capture::PixelFormat::Grey;
        f.planes[0] = {luma.data(), kWidth, 1, withFd ? fd : -1, 0};
        f.planeCount = 1;
        return f;
    }

    std::vector<std::uint8_t> luma;
    int fd = -1;
};

TEST(EglImport, HeadlessLlvmpipeUploadsFramesWithAndWithoutAnFd) {
    if (const std::string why = eglUnavailable(); !why.empty()) GTEST_SKIP() << why;
    CompositorConfig config;
    config.backend = "egl";
    config.width = kWidth;
    config.height = kHeight;
    std::unique_ptr<GlesCompositor> gles = createEglCompositor(config);
    config.backend = "software";
    std::unique_ptr<Compositor> reference = createCompositor(config);

    FdFrame source;
    ASSERT_GE(source.fd, 0) << "memfd_create: " << std::strerror(errno);
    for (const bool withFd : {true, false, true}) {
        const capture::Frame frame = source.frame(withFd);
        gles->drawVideo(frame);
        reference->drawVideo(frame);
        const FramebufferView drawn = gles->finish();
        const FramebufferView expected = reference->finish();
        int worst = 0;
        for (int y = 0; y < kHeight; ++y) {
            for (int x = 0; x < kWidth; ++x) {
                worst = std::max(worst, test::channelDiff(drawn.at(x, y), expected.at(x, y)));
            }
        }
        EXPECT_EQ(worst, 0) << (withFd ? "with" : "without") << " an fd";
    }
    // A memfd is no dma-buf: whether or not this EGL offers import, every
    // frame must have been uploaded.
    EXPECT_EQ(gles->videoCounters().uploaded, 3U);
    EXPECT_EQ(gles->videoCounters().imported, 0U);
}

TEST(EglImport, ImporterNamesWhatIsMissingAndRefusesWhatIsNoDmabuf) {
    if (const std::string why = eglUnavailable(); !why.empty()) GTEST_SKIP() << why;
    egl::HeadlessEgl context;
    egl::DmabufImporter importer(context);
    const bool offered = context.hasEglExtension("EGL_EXT_image_dma_buf_import") &&
                         context.hasEglExtension("EGL_KHR_image_base") &&
                         context.hasGlExtension("GL_OES_EGL_image") &&
                         !egl::isSoftwareRenderer(context.renderer());
    EXPECT_EQ(importer.available(), offered);
    std::cout << "headless " << context.renderer() << " (" << context.platform() << "): import "
              << (importer.available() ? "offered" : importer.unavailableReason()) << "\n";
    if (!importer.available()) {
        EXPECT_TRUE(importer.unavailableReason().find("offered") != std::string::npos ||
                    importer.unavailableReason().find("software renderer") != std::string::npos)
            << importer.unavailableReason();
    }
    FdFrame source;
    ASSERT_GE(source.fd, 0);
    // No fd: nothing to import. A memfd: the driver refuses it (or there is
    // no import at all); the second time the refusal is remembered.
    EXPECT_EQ(importer.textureFor(source.frame(false)), 0U);
    EXPECT_EQ(importer.textureFor(source.frame(true)), 0U);
    EXPECT_EQ(importer.textureFor(source.frame(true)), 0U);
    EXPECT_EQ(importer.imported(), 0U);
    // Packed RGB is never imported: the compositor converts it.
    capture::Frame rgb = source.frame(true);
    rgb.format = capture::PixelFormat::Rgb24;
    EXPECT_EQ(importer.textureFor(rgb), 0U);
}

// Colour frames whose planes name an fd (a memfd, no dma-buf) fall back to
// the upload of every plane and are drawn in colour as the software backend
// draws them; so is packed RGB, which is never imported.
TEST(EglImport, ColourFramesWithAnFdThatIsNoDmabufAreUploaded) {
    if (const std::string why = eglUnavailable(); !why.empty()) GTEST_SKIP() << why;
    CompositorConfig config;
    config.backend = "egl";
    config.width = kWidth;
    config.height = kHeight;
    std::unique_ptr<GlesCompositor> gles = createEglCompositor(config);
    config.backend = "software";
    std::unique_ptr<Compositor> reference = createCompositor(config);
    FdFrame source;  // only its fd
    ASSERT_GE(source.fd, 0);
    std::uint64_t frames = 0;
    for (const capture::PixelFormat format :
         {capture::PixelFormat::Nv12, capture::PixelFormat::Yuv420, capture::PixelFormat::Yuyv,
          capture::PixelFormat::Rgb24}) {
        const test::ColourFrame video(format, kWidth, kHeight, 0);
        capture::Frame frame = video.frame();
        for (int p = 0; p < frame.planeCount; ++p) {
            frame.planes[static_cast<std::size_t>(p)].dmabufFd = source.fd;
        }
        gles->drawVideo(frame);
        reference->drawVideo(frame);
        ++frames;
        const FramebufferView drawn = gles->finish();
        const FramebufferView expected = reference->finish();
        int worst = 0;
        long coloured = 0;
        for (int y = 0; y < kHeight; ++y) {
            for (int x = 0; x < kWidth; ++x) {
                worst = std::max(worst, test::channelDiff(drawn.at(x, y), expected.at(x, y)));
                const Xrgb p = drawn.at(x, y);
                coloured += ((p >> 16) & 0xFF) != (p & 0xFF) || ((p >> 8) & 0xFF) != (p & 0xFF);
            }
        }
        EXPECT_LE(worst, 1) << capture::pixelFormatName(format);
        EXPECT_GT(coloured, kWidth * kHeight / 4) << capture::pixelFormatName(format);
    }
    EXPECT_EQ(gles->videoCounters().uploaded, frames);
    EXPECT_EQ(gles->videoCounters().imported, 0U);
}

}  // namespace
}  // namespace marq::gfx
