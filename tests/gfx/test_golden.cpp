// Golden images: the same frame (video, marker cubes, overlay) rendered by
// the software backend and by GLES2 on headless EGL must match within a
// small per-pixel tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "golden_support.h"
#include "marq/base/error.h"
#include "marq/gfx/compositor.h"

namespace marq::gfx {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;

CameraModel smallCamera() {
    CameraModel camera;
    camera.width = kWidth;
    camera.height = kHeight;
    camera.fx = camera.fy = 140;
    camera.cx = 79.5;
    camera.cy = 59.5;
    return camera;
}

Pose tiltedPose(double x, double y, double z, double angle) {
    // Face towards the camera (as in the compositor tests), turned about the
    // marker's y and x axes so three cube faces show.
    Pose pose;
    const Mat3 facing = Vec3(1, -1, -1).asDiagonal();
    pose.R = facing * Eigen::AngleAxisd(angle, Vec3::UnitY()).toRotationMatrix() *
             Eigen::AngleAxisd(-angle * 0.7, Vec3::UnitX()).toRotationMatrix();
    pose.t = Vec3(x, y, z);
    return pose;
}

struct Scene {
    std::vector<std::uint8_t> luma;
    std::vector<track::Detection> detections;
    capture::Frame frame;

    explicit Scene(int stridePadding) {
        const int stride = kWidth + stridePadding;
        luma.assign(static_cast<std::size_t>(stride) * kHeight, 0);
        for (int y = 0; y < kHeight; ++y) {
            for (int x = 0; x < kWidth; ++x) {
                luma[static_cast<std::size_t>(y) * stride + x] =
                    static_cast<std::uint8_t>(40 + (x * 3 + y * 2) % 170);
            }
        }
        frame.width = kWidth;
        frame.height = kHeight;
        frame.planes[0] = {luma.data(), stride};
        frame.planeCount = 1;
        const CameraModel camera = smallCamera();
        for (int i = 0; i < 2; ++i) {
            track::Detection d;
            d.id = 4 + i;
            d.hasPose = true;
            d.markerToCamera = tiltedPose(-0.05 + 0.1 * i, 0.01, 0.45 + 0.1 * i, 0.5 + 0.3 * i);
            const auto corners = markerCornersInMarkerFrame(0.06);
            for (std::size_t c = 0; c < 4; ++c) {
                d.corners[c] = *camera.project(d.markerToCamera.apply(corners[c]));
            }
            detections.push_back(d);
        }
    }
};

std::vector<Xrgb> render(Compositor& compositor, const Scene& scene) {
    compositor.drawVideo(scene.frame);
    compositor.drawScene(scene.detections);
    compositor.drawOverlay(scene.detections);
    const FramebufferView view = compositor.finish();
    std::vector<Xrgb> pixels;
    for (int y = 0; y < view.height; ++y) {
        for (int x = 0; x < view.width; ++x) pixels.push_back(view.at(x, y));
    }
    return pixels;
}

std::unique_ptr<Compositor> make(const std::string& backend) {
    CompositorConfig config;
    config.backend = backend;
    config.width = kWidth;
    config.height = kHeight;
    config.camera = smallCamera();
    config.markerSizeM = 0.06;
    return createCompositor(config);
}

TEST(Golden, SoftwareAndGlesDrawTheSameFrame) {
    std::string reason;
    auto gl = test::makeEglOrSayWhy(make, reason);
    if (!gl) GTEST_SKIP() << reason;
    auto software = make("software");
    for (const int padding : {0, 13}) {
        const Scene scene(padding);
        const std::vector<Xrgb> a = render(*software, scene);
        const std::vector<Xrgb> b = render(*gl, scene);
        ASSERT_EQ(a.size(), b.size());
        long differing = 0;  // beyond the tolerance
        long exact = 0;
        long sceneChanged = 0;  // pixels that are not the video
        int worst = 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
            const int d = test::channelDiff(a[i], b[i]);
            worst = std::max(worst, d);
            differing += d > 3;
            exact += d == 0;
            const std::uint8_t video = scene.luma[(i / kWidth) * (kWidth + padding) + i % kWidth];
            sceneChanged += a[i] != Xrgb{video} * 0x010101U;
        }
        // The scene must be on screen for the comparison to mean something.
        EXPECT_GT(sceneChanged, 1000) << "padding " << padding;
        // Edge pixels whose centre lies within float rounding of a triangle
        // edge and texels at a checker border may go either way; everything
        // else is within 3 of 255 per channel.
        EXPECT_LE(differing, static_cast<long>(a.size()) / 200)
            << "padding " << padding << ": " << differing << " pixels differ by more than 3, worst "
            << worst;
        EXPECT_GE(exact, static_cast<long>(a.size()) * 9 / 10) << "padding " << padding;
        std::cout << "golden: padding " << padding << ": " << exact << " of " << a.size()
                  << " pixels identical, " << differing << " beyond 3, worst " << worst << "\n";
    }
}

TEST(Golden, BackendNamesAreListed) {
    const auto names = compositorBackends();
    ASSERT_FALSE(names.empty());
    EXPECT_EQ(names.front(), "software");
}

}  // namespace
}  // namespace marq::gfx
