// The KMS backend on a real display: run on the emulated board by
// hil/scenarios/kms-overlay.sh with MARQ_TEST_DRM_DEVICE naming vkms's card
// (vkms enable_overlay=1, writeback on). For each plane layout it draws
// frames of video, marker cubes and overlays, checks every finished picture
// against the software backend's, then has the display's writeback connector
// copy what it shows and checks that too: with two planes that is the
// hardware blending the scene plane over the video plane.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "kms/kms_compositor.h"
#include "marq/gfx/compositor.h"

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

CameraModel camera() {
    CameraModel c;
    c.width = kWidth;
    c.height = kHeight;
    c.fx = 250;
    c.fy = 250;
    c.cx = 159.5;
    c.cy = 119.5;
    return c;
}

/// A marker tilted towards the camera, drifting across the picture.
track::Detection marker(int index, int id, double x) {
    track::Detection d;
    d.id = id;
    d.hasPose = true;
    const double a = 0.5;
    Eigen::Matrix3d tilt;
    tilt << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
    d.markerToCamera.R = Vec3(1, -1, -1).asDiagonal() * tilt;
    d.markerToCamera.t = Vec3(x + 0.005 * index, 0.02, 0.5);
    const Vec2 c(kWidth / 2.0 + 500 * (x + 0.005 * index), kHeight / 2.0 + 10);
    d.corners = {c + Vec2(-20, 20), c + Vec2(20, 20), c + Vec2(20, -20), c + Vec2(-20, -20)};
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
    config.markerSizeM = 0.08;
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
    FramebufferView shown{};
    for (int i = 0; i < kFrames; ++i) {
        const capture::Frame frame = video.frame(i);
        const std::vector<track::Detection> detections = {marker(i, 3, -0.06), marker(i, 17, 0.05)};
        for (Compositor* c : {static_cast<Compositor*>(kms.get()), reference.get()}) {
            c->drawVideo(frame);
            c->drawScene(detections);
            c->drawOverlay(detections);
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
        c->drawOverlay({});
    }
    shown = kms->finish();
    std::string afterFirst;
    EXPECT_EQ(differing(shown, reference->finish(), afterFirst), 0)
        << "the frame after the writeback: first " << afterFirst;
    kms->drawVideo(frame);  // waits for that frame's page flip
}

INSTANTIATE_TEST_SUITE_P(Layouts, KmsBoard, ::testing::Values("auto", "one"));

}  // namespace
}  // namespace marq::gfx
