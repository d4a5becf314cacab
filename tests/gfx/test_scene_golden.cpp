// Golden images for scene files: markers.xml (a textured cube, the glTF box
// mid-animation) drawn through the draw list by the software backend and by
// GLES2 on headless EGL must match within a small per-pixel tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "golden_support.h"
#include "marq/base/error.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/scene_file.h"

namespace marq::gfx::scene {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;

CameraModel camera() {
    CameraModel c;
    c.width = kWidth;
    c.height = kHeight;
    c.fx = c.fy = 140;
    c.cx = 76.5;  // off centre: the projection is off-axis
    c.cy = 61.0;
    return c;
}

Detection tilted(int id, const Vec3& t, double angle) {
    Detection d;
    d.id = id;
    d.hasPose = true;
    const Mat3 facing = Vec3(1, -1, -1).asDiagonal();
    d.markerToCamera.R = facing * Eigen::AngleAxisd(angle, Vec3::UnitY()).toRotationMatrix() *
                         Eigen::AngleAxisd(-angle * 0.7, Vec3::UnitX()).toRotationMatrix();
    d.markerToCamera.t = t;
    return d;
}

std::unique_ptr<Compositor> make(const std::string& backend) {
    CompositorConfig config;
    config.backend = backend;
    config.width = kWidth;
    config.height = kHeight;
    config.camera = camera();
    return createCompositor(config);
}

std::vector<Xrgb> draw(Compositor& compositor, const capture::Frame& frame, const DrawList& list) {
    compositor.drawVideo(frame);
    compositor.drawMeshes(list);
    const FramebufferView view = compositor.finish();
    std::vector<Xrgb> pixels;
    for (int y = 0; y < view.height; ++y) {
        for (int x = 0; x < view.width; ++x) pixels.push_back(view.at(x, y));
    }
    return pixels;
}

TEST(SceneGolden, SoftwareAndGlesDrawTheSameSceneFile) {
    std::string reason;
    auto gl = gfx::test::makeEglOrSayWhy(make, reason);
    if (!gl) GTEST_SKIP() << reason;
    std::unique_ptr<Scene> scene;
    try {
        scene = loadSceneFile(std::filesystem::path(MARQ_TEST_DATA_DIR) / "scenes" / "markers.xml",
                              {camera(), kWidth, kHeight});
    } catch (const Error& e) {
        if (std::string(e.what()).find("no glTF support") != std::string::npos) {
            GTEST_SKIP() << "built without MARQ_WITH_GLTF";
        }
        throw;
    }
    auto software = make("software");

    std::vector<std::uint8_t> luma(static_cast<std::size_t>(kWidth) * kHeight);
    for (int y = 0; y < kHeight; ++y) {
        for (int x = 0; x < kWidth; ++x) {
            luma[static_cast<std::size_t>(y) * kWidth + x] =
                static_cast<std::uint8_t>(30 + (x * 2 + y * 3) % 150);
        }
    }
    capture::Frame frame;
    frame.width = kWidth;
    frame.height = kHeight;
    frame.planes[0] = {luma.data(), kWidth};
    frame.planeCount = 1;
    const std::vector<Detection> markers{tilted(4, Vec3(-0.05, 0.01, 0.42), 0.5),
                                         tilted(5, Vec3(0.06, -0.01, 0.40), -0.6)};
    DrawList list;
    // Three moments of the glTF box's "spin": rest, mid-turn, scaled up.
    for (const double timeS : {0.0, 0.7, 1.4}) {
        scene->update({markers, timeS});
        scene->render(list);
        ASSERT_EQ(list.items.size(), 2U);
        const std::vector<Xrgb> a = draw(*software, frame, list);
        const std::vector<Xrgb> b = draw(*gl, frame, list);
        ASSERT_EQ(a.size(), b.size());
        long differing = 0;
        long exact = 0;
        long drawn = 0;  // pixels that are not the video
        int worst = 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
            const int d = gfx::test::channelDiff(a[i], b[i]);
            worst = std::max(worst, d);
            differing += d > 3;
            exact += d == 0;
            drawn += a[i] != Xrgb{luma[i]} * 0x010101U;
        }
        EXPECT_GT(drawn, 800) << "t " << timeS << ": the scene must be on screen";
        EXPECT_LE(differing, static_cast<long>(a.size()) / 200)
            << "t " << timeS << ": " << differing << " pixels differ by more than 3, worst "
            << worst;
        EXPECT_GE(exact, static_cast<long>(a.size()) * 9 / 10) << "t " << timeS;
        std::cout << "scene golden: t " << timeS << " s: " << drawn << " scene pixels, " << exact
                  << " of " << a.size() << " identical, " << differing << " beyond 3, worst "
                  << worst << "\n";
    }
}

}  // namespace
}  // namespace marq::gfx::scene
