// The KMS backend on a real display: run on the emulated board by
// hil/scenarios/kms-overlay.sh with MARQ_TEST_DRM_DEVICE naming vkms's card
// (vkms enable_overlay=1, writeback on). For each plane layout it draws
// frames of video, marker cubes and overlays, checks every finished picture
// against the software backend's, then has the display's writeback connector
// copy what it shows and checks that too: with two planes that is the
// hardware blending the scene plane over the video plane.
// With MARQ_TEST_V4L2_DEVICE (a vivid capture node) it also streams RGB565
// camera buffers, exported as dma-bufs, through the zero-copy path: vkms's
// primary plane scans the capture buffers out as they are (a 640x480 mode),
// the scene on the overlay plane above.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "kms/kms_compositor.h"
#include "marq/base/error.h"
#include "marq/base/log.h"
#include "marq/capture/v4l2_source.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/marker_content.h"
#include "support/alloc_counter.h"

namespace marq::gfx {
namespace {

constexpr int kWidth = 320;
constexpr int kHeight = 240;
constexpr int kFrames = 12;

struct Video {
    Video() : luma(static_cast<std::size_t>(kWidth) * kHeight) {}
    capture::Frame frame(int index) {
        for (int y = 0; y < kHeight; ++y) {
            for (int x = 0; x < kWidth; ++x) {
                luma[static_cast<std::size_t>(y) * kWidth + x] =
                    static_cast<std::uint8_t>(x + 2 * y + 7 * index);
            }
        }
        capture::Frame f;
        f.width = kWidth;
        f.height = kHeight;
        f.format = capture::PixelFormat::Grey;
        f.planes[0] = {luma.data(), kWidth};
        f.planeCount = 1;
        return f;
    }
    std::vector<std::uint8_t> luma;
};

CameraModel camera(int width = kWidth, int height = kHeight) {
    CameraModel c;
    c.width = width;
    c.height = height;
    c.fx = 250.0 * width / kWidth;
    c.fy = c.fx;
    c.cx = (width - 1) / 2.0;
    c.cy = (height - 1) / 2.0;
    return c;
}

/// The frame loop's content for the markers, built into lists made once:
/// cubes 8 cm wide and the overlay.
struct MarkerContent {
    MarkerScene cubes{0.08};
    DrawList list;
    RectList overlay;

    void draw(Compositor& compositor, std::span<const Detection> detections, int width = kWidth,
              int height = kHeight) {
        cubes.build(detections, list);
        compositor.drawMeshes(list);
        overlay.reset(width, height);
        drawMarkerOverlay(overlay, detections);
        compositor.drawRects(overlay);
    }
};

/// A marker tilted towards the camera, drifting across the picture.
Detection marker(int index, int id, double x, int width = kWidth, int height = kHeight) {
    Detection d;
    d.id = id;
    d.hasPose = true;
    const double a = 0.5;
    Eigen::Matrix3d tilt;
    tilt << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
    d.markerToCamera.R = Vec3(1, -1, -1).asDiagonal() * tilt;
    d.markerToCamera.t = Vec3(x + 0.005 * index, 0.02, 0.5);
    const double scale = static_cast<double>(width) / kWidth;
    const Vec2 c(width / 2.0 + 500 * scale * (x + 0.005 * index), height / 2.0 + 10 * scale);
    const double h = 20 * scale;
    d.corners = {c + Vec2(-h, h), c + Vec2(h, h), c + Vec2(h, -h), c + Vec2(-h, -h)};
    return d;
}

long differing(const FramebufferView& a, const FramebufferView& b, std::string& first) {
    long n = 0;
    for (int y = 0; y < a.height; ++y) {
        for (int x = 0; x < a.width; ++x) {
            const Xrgb pa = a.at(x, y) & 0xFFFFFFU;
            const Xrgb pb = b.at(x, y) & 0xFFFFFFU;
            if (pa != pb && n++ == 0) {
                first = "(" + std::to_string(x) + "," + std::to_string(y) + ") " +
                        std::to_string(pa) + " vs " + std::to_string(pb);
            }
        }
    }
    return n;
}

class KmsBoard : public ::testing::TestWithParam<const char*> {};

TEST_P(KmsBoard, DisplayShowsWhatTheSoftwareBackendDraws) {
    const char* device = std::getenv("MARQ_TEST_DRM_DEVICE");
    if (device == nullptr || *device == '\0') {
        GTEST_SKIP() << "MARQ_TEST_DRM_DEVICE is not set (run on the emulated board: "
                        "hil/run kms-overlay)";
    }
    CompositorConfig config;
    config.backend = "kms";
    config.width = kWidth;
    config.height = kHeight;
    config.camera = camera();
    config.device = device;
    config.planes = GetParam();
    std::unique_ptr<KmsCompositor> kms = createKmsCompositor(config);
    config.backend = "software";
    std::unique_ptr<Compositor> reference = createCompositor(config);
    const bool expectTwo =
        std::string(GetParam()) == "auto" && std::getenv("MARQ_TEST_KMS_OVERLAY") != nullptr;
    EXPECT_EQ(kms->twoPlanes(), expectTwo);
    std::cout << "layout: " << (kms->twoPlanes() ? "two planes" : "one plane") << "\n";

    Video video;
    MarkerContent content;
    FramebufferView shown{};
    for (int i = 0; i < kFrames; ++i) {
        const capture::Frame frame = video.frame(i);
        const std::vector<Detection> detections = {marker(i, 3, -0.06), marker(i, 17, 0.05)};
        for (Compositor* c : {static_cast<Compositor*>(kms.get()), reference.get()}) {
            c->drawVideo(frame);
            content.draw(*c, detections);
        }
        shown = kms->finish();
        const FramebufferView expected = reference->finish();
        std::string first;
        EXPECT_EQ(differing(shown, expected, first), 0) << "frame " << i << ": first " << first;
    }
    // The display's own copy of the last frame, through its writeback
    // connector. vkms (6.1) lets no two encoders share the CRTC, so the
    // backend takes the display off the CRTC for that commit; a refused
    // commit is a failure.
    const FramebufferView written = kms->readWriteback();
    const FramebufferView expected = reference->finish();
    std::string first;
    long drawnPixels = 0;
    for (int y = 0; y < kHeight; ++y) {
        for (int x = 0; x < kWidth; ++x) {
            const Xrgb p = expected.at(x, y) & 0xFFFFFFU;
            const auto r = (p >> 16) & 0xFFU, g = (p >> 8) & 0xFFU, b = p & 0xFFU;
            drawnPixels += r != g || g != b;  // the video is grey; the scene is not
        }
    }
    EXPECT_GT(drawnPixels, 1000) << "the scene must cover part of the picture";
    const long wrong = differing(written, expected, first);
    EXPECT_EQ(wrong, 0) << "writeback: first " << first;
    std::cout << "writeback: " << kWidth * kHeight - wrong << " of " << kWidth * kHeight
              << " pixels as drawn, " << drawnPixels << " of them scene\n";

    // The display is back on the CRTC: the next frame flips as before.
    const capture::Frame frame = video.frame(kFrames);
    for (Compositor* c : {static_cast<Compositor*>(kms.get()), reference.get()}) {
        c->drawVideo(frame);
        content.draw(*c, {});
    }
    shown = kms->finish();
    std::string afterFirst;
    EXPECT_EQ(differing(shown, reference->finish(), afterFirst), 0)
        << "the frame after the writeback: first " << afterFirst;
    kms->drawVideo(frame);  // waits for that frame's page flip
    // Frames handed over without their owner cannot be held: the CPU draws them.
    const KmsVideoCounters counters = kms->videoCounters();
    EXPECT_EQ(counters.scannedOut, 0U);
    EXPECT_EQ(counters.drawn, static_cast<std::uint64_t>(kFrames + 2));
    EXPECT_EQ(kms->videoPath().rfind("video drawn by the CPU", 0), 0U) << kms->videoPath();
    std::cout << "video path: " << kms->videoPath() << "\n";
}

INSTANTIATE_TEST_SUITE_P(Layouts, KmsBoard, ::testing::Values("auto", "one"));

// What the display shows for an RGB565 pixel: vkms (Linux 6.1.194
// vkms_formats.c) widens each channel to 16 bits, round(v * 65535 / 31),
// and narrows it to 8, round(c / 257): round(v * 255 / 31), where no value
// falls on a half.
Xrgb shownRgb565(std::uint16_t pixel) {
    const std::uint32_t r = pixel >> 11, g = (pixel >> 5) & 0x3FU, b = pixel & 0x1FU;
    return ((r * 255 + 15) / 31) << 16 | ((g * 255 + 31) / 63) << 8 | (b * 255 + 15) / 31;
}

capture::Frame greyFrame(const std::vector<std::uint8_t>& luma, int width, int height) {
    capture::Frame f;
    f.width = width;
    f.height = height;
    f.format = capture::PixelFormat::Grey;
    f.planes[0] = {luma.data(), width};
    f.planeCount = 1;
    return f;
}

constexpr int kCaptureWidth = 640;
constexpr int kCaptureHeight = 480;
constexpr int kStreamedFrames = 24;  // six times the source's four buffers
constexpr int kWarmUpFrames = 8;     // every buffer has come round twice

TEST(KmsZeroCopy, CaptureBuffersScannedOutAsTheyAre) {
    const char* card = std::getenv("MARQ_TEST_DRM_DEVICE");
    const char* videoNode = std::getenv("MARQ_TEST_V4L2_DEVICE");
    if (card == nullptr || *card == '\0' || videoNode == nullptr || *videoNode == '\0') {
        GTEST_SKIP() << "MARQ_TEST_DRM_DEVICE and MARQ_TEST_V4L2_DEVICE are not set (run on the "
                        "emulated board: hil/run kms-overlay)";
    }
    setLogLevel(LogLevel::Info);  // the path chosen goes to the log
    capture::V4l2Config v4l2;
    v4l2.device = videoNode;
    v4l2.width = kCaptureWidth;
    v4l2.height = kCaptureHeight;
    v4l2.formats = {capture::PixelFormat::Rgb565};
    v4l2.exportDmabuf = true;
    v4l2.buffers = 4;
    v4l2.fps = 30;
    std::unique_ptr<capture::V4l2Source> source;
    try {
        source = std::make_unique<capture::V4l2Source>(v4l2);
    } catch (const Error& e) {
        FAIL() << videoNode << " does not stream rgb565: " << e.what();
    }
    const capture::StreamInfo& info = source->info();
    ASSERT_EQ(info.width, kCaptureWidth);
    ASSERT_EQ(info.height, kCaptureHeight);

    CompositorConfig config;
    config.backend = "kms";
    config.width = info.width;
    config.height = info.height;
    config.camera = camera(info.width, info.height);
    config.device = card;
    config.planes = "auto";
    std::unique_ptr<KmsCompositor> kms = createKmsCompositor(config);
    config.backend = "software";
    std::unique_ptr<Compositor> reference = createCompositor(config);
    ASSERT_TRUE(kms->twoPlanes());

    capture::FrameRef frame;
    std::array<bool, 32> slotSeen{};
    int distinctBuffers = 0;
    long allocations = 0;
    int mostHeld = 0;
    bool everyFrameHasDmabuf = true;
    std::vector<Detection> detections;
    MarkerContent content;
    for (int i = 0; i < kStreamedFrames; ++i) {
        ASSERT_TRUE(nextFrame(*source, frame)) << "frame " << i << ": the source gave no frame";
        everyFrameHasDmabuf = everyFrameHasDmabuf && frame->planes[0].dmabufFd >= 0;
        if (frame.slotIndex() < slotSeen.size() && !slotSeen[frame.slotIndex()]) {
            slotSeen[frame.slotIndex()] = true;
            ++distinctBuffers;
        }
        detections = {marker(i, 3, -0.06, info.width, info.height),
                      marker(i, 17, 0.05, info.width, info.height)};
        if (i >= kWarmUpFrames) test::startCountingAllocations();
        kms->drawVideo(*frame, frame);
        content.draw(*kms, detections, info.width, info.height);
        kms->finish();
        if (i >= kWarmUpFrames) allocations += test::stopCountingAllocations();
        // Queued by this finish() and, until its flip, the one on screen.
        mostHeld = std::max(mostHeld, kms->videoCounters().buffersHeld);
        EXPECT_EQ(frame.useCount(), 2) << "frame " << i << ": the test's and the queued copy";
    }
    EXPECT_TRUE(everyFrameHasDmabuf) << "the V4L2 source exported no dma-buf";
    const KmsVideoCounters counters = kms->videoCounters();
    std::cout << "video path: " << kms->videoPath() << "\n";
    EXPECT_EQ(kms->videoPath().rfind("video zero-copy", 0), 0U) << kms->videoPath();
    EXPECT_EQ(counters.scannedOut, static_cast<std::uint64_t>(kStreamedFrames));
    EXPECT_EQ(counters.drawn, 0U) << "the CPU drew video frames";
    EXPECT_EQ(counters.framebuffersAdded, static_cast<std::uint64_t>(distinctBuffers))
        << "one framebuffer per capture buffer";
    EXPECT_LE(distinctBuffers, 4);
    EXPECT_EQ(allocations, 0) << "allocations in " << kStreamedFrames - kWarmUpFrames
                              << " frames after warm-up";
    EXPECT_LE(mostHeld, 2);
    std::cout << "zero-copy: " << counters.scannedOut << " of " << kStreamedFrames
              << " frames scanned out, " << counters.drawn << " drawn by the CPU, "
              << counters.framebuffersAdded << " framebuffers for " << distinctBuffers
              << " capture buffers, " << allocations << " allocations in "
              << kStreamedFrames - kWarmUpFrames << " frames after warm-up, at most " << mostHeld
              << " buffers held\n";

    // The display's own composition of the last frame. The scene pixels are
    // what the software backend draws over any video: those equal over black
    // and over white. The rest must be the capture buffer's RGB565 as the
    // display shows it.
    const FramebufferView written = kms->readWriteback();
    const std::vector<std::uint8_t> black(static_cast<std::size_t>(info.width) * info.height, 0);
    const std::vector<std::uint8_t> white(black.size(), 255);
    std::vector<Xrgb> overBlack(black.size());
    for (const auto* luma : {&black, &white}) {
        reference->drawVideo(greyFrame(*luma, info.width, info.height));
        content.draw(*reference, detections, info.width, info.height);
        const FramebufferView drawn = reference->finish();
        for (int y = 0; y < info.height; ++y) {
            for (int x = 0; x < info.width; ++x) {
                Xrgb& expected = overBlack[static_cast<std::size_t>(y) * info.width + x];
                const Xrgb p = drawn.at(x, y) & 0xFFFFFFU;
                if (luma == &black) {
                    expected = p;
                } else if (expected != p) {
                    expected = 0xFF000000U;  // the video shows here
                }
            }
        }
    }
    const capture::Plane& pixels = frame->planes[0];
    long wrong = 0, scene = 0, colour = 0;
    std::string first;
    for (int y = 0; y < info.height; ++y) {
        for (int x = 0; x < info.width; ++x) {
            Xrgb expected = overBlack[static_cast<std::size_t>(y) * info.width + x];
            if (expected == 0xFF000000U) {
                std::uint16_t p = 0;
                std::memcpy(
                    &p, pixels.data + static_cast<std::ptrdiff_t>(y) * pixels.stride + 2 * x, 2);
                expected = shownRgb565(p);
                const Xrgb r = expected >> 16, g = (expected >> 8) & 0xFFU, b = expected & 0xFFU;
                colour += r != g || g != b;
            } else {
                ++scene;
            }
            const Xrgb got = written.at(x, y) & 0xFFFFFFU;
            if (got != expected && wrong++ == 0) {
                first = "(" + std::to_string(x) + "," + std::to_string(y) + ") " +
                        std::to_string(got) + " vs " + std::to_string(expected);
            }
        }
    }
    // And the software backend's own drawing of the frame (its RGB565
    // conversion rounds as vkms does, paint/video.h).
    reference->drawVideo(*frame);
    content.draw(*reference, detections, info.width, info.height);
    const FramebufferView drawn = reference->finish();
    std::string firstDrawn;
    const long differ = differing(written, drawn, firstDrawn);
    EXPECT_EQ(differ, 0) << "the software backend's drawing of the frame: first " << firstDrawn;
    EXPECT_GT(scene, 1000) << "the scene must cover part of the picture";
    EXPECT_GT(colour, 1000) << "the camera's colour must show";
    EXPECT_EQ(wrong, 0) << "zero-copy writeback: first " << first;
    const long total = static_cast<long>(info.width) * info.height;
    std::cout << "zero-copy writeback: " << total - wrong << " of " << total << " pixels as shown, "
              << scene << " of them scene, " << colour << " video pixels in colour; "
              << total - differ << " equal to the software backend's drawing of the frame\n";

    // Shutting down takes the capture buffer off the plane and gives back
    // every buffer: the test holds the only reference left.
    kms.reset();
    EXPECT_EQ(frame.useCount(), 1);
    frame.reset();
    for (int i = 0; i < 8; ++i) {
        ASSERT_TRUE(nextFrame(*source, frame)) << "after shutdown, frame " << i;
    }
}

}  // namespace
}  // namespace marq::gfx
