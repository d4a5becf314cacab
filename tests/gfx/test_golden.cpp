// Golden images: the same frame (video, marker cubes, overlay) rendered by
// the software backend and by GLES2 on headless EGL must match within a
// small per-pixel tolerance; so must the colour video background of every
// capture format (BT.601 in the fragment shader, the CPU's integer maths).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "colour_frames.h"
#include "golden_support.h"
#include "marq/base/error.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/marker_content.h"

namespace marq::gfx {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;
constexpr double kMarkerSizeM = 0.06;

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
    std::vector<Detection> detections;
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
            Detection d;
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

std::vector<Xrgb> render(Compositor& compositor, const capture::Frame& frame,
                         const std::vector<Detection>& detections) {
    // The content as the frame loop builds it: cubes (drawn only by a
    // compositor with the calibration) and the overlay.
    const MarkerScene cubes(kMarkerSizeM);
    DrawList cubeList;
    cubes.build(detections, cubeList);
    RectList overlay(frame.width, frame.height);
    drawMarkerOverlay(overlay, detections);
    compositor.drawVideo(frame);
    compositor.drawMeshes(cubeList);
    compositor.drawRects(overlay);
    const FramebufferView view = compositor.finish();
    std::vector<Xrgb> pixels;
    for (int y = 0; y < view.height; ++y) {
        for (int x = 0; x < view.width; ++x) pixels.push_back(view.at(x, y));
    }
    return pixels;
}

std::unique_ptr<Compositor> make(const std::string& backend, int width, int height) {
    CompositorConfig config;
    config.backend = backend;
    config.width = width;
    config.height = height;
    if (width == kWidth && height == kHeight) {
        config.camera = smallCamera();
    }
    return createCompositor(config);
}

std::unique_ptr<Compositor> make(const std::string& backend) {
    return make(backend, kWidth, kHeight);
}

/// How two pictures agree, judged as the golden tests judge.
struct Agreement {
    long exact = 0;
    long beyond = 0;  ///< pixels differing by more than 3
    long total = 0;
    int worst = 0;
};

Agreement compare(const std::vector<Xrgb>& a, const std::vector<Xrgb>& b) {
    Agreement agreement;
    for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) {
        const int d = test::channelDiff(a[i], b[i]);
        agreement.worst = std::max(agreement.worst, d);
        agreement.beyond += d > 3;
        agreement.exact += d == 0;
        ++agreement.total;
    }
    return agreement;
}

TEST(Golden, SoftwareAndGlesDrawTheSameFrame) {
    std::string reason;
    auto gl = test::makeEglOrSayWhy([](const std::string& b) { return make(b); }, reason);
    if (!gl) GTEST_SKIP() << reason;
    auto software = make("software");
    for (const int padding : {0, 13}) {
        const Scene scene(padding);
        const std::vector<Xrgb> a = render(*software, scene.frame, scene.detections);
        const std::vector<Xrgb> b = render(*gl, scene.frame, scene.detections);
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

// Colour bars and a pattern through every byte value, in every capture
// format, odd sizes and padded strides (GL_EXT_unpack_subimage's row
// length, or row by row when the padding is no whole number of texels).
TEST(Golden, ColourVideoOfEveryFormatDrawnAlikeBySoftwareAndGles) {
    struct Shape {
        int width, height, padding;
    };
    std::string reason;
    if (!test::makeEglOrSayWhy([](const std::string& b) { return make(b); }, reason))
        GTEST_SKIP() << reason;
    for (const Shape shape : {Shape{kWidth, kHeight, 0}, Shape{161, 121, 13}, Shape{97, 33, 24}}) {
        auto software = make("software", shape.width, shape.height);
        auto gl = make("egl", shape.width, shape.height);
        for (const capture::PixelFormat format : capture::kAllPixelFormats) {
            const std::string name =
                std::string(capture::pixelFormatName(format)) + " " + std::to_string(shape.width) +
                "x" + std::to_string(shape.height) + " padding " + std::to_string(shape.padding);
            const test::ColourFrame video(format, shape.width, shape.height, shape.padding);
            const capture::Frame frame = video.frame();
            const Agreement agreement =
                compare(render(*software, frame, {}), render(*gl, frame, {}));
            ASSERT_EQ(agreement.total, static_cast<long>(shape.width) * shape.height) << name;
            EXPECT_LE(agreement.beyond, agreement.total / 200)
                << name << ": worst " << agreement.worst;
            EXPECT_GE(agreement.exact, agreement.total * 9 / 10) << name;
            std::cout << "golden colour video " << name << ": " << agreement.exact << " of "
                      << agreement.total << " pixels identical, worst " << agreement.worst << "\n";
        }
    }
}

// The full frame (cubes, overlay) over a coloured NV12 and YUYV video.
TEST(Golden, ScenesOverColourVideoDrawnAlike) {
    std::string reason;
    auto gl = test::makeEglOrSayWhy([](const std::string& b) { return make(b); }, reason);
    if (!gl) GTEST_SKIP() << reason;
    auto software = make("software");
    const Scene scene(0);
    for (const capture::PixelFormat format :
         {capture::PixelFormat::Nv12, capture::PixelFormat::Yuyv}) {
        const std::string name(capture::pixelFormatName(format));
        const test::ColourFrame video(format, kWidth, kHeight, 5);
        const capture::Frame frame = video.frame();
        const std::vector<Xrgb> background = render(*software, frame, {});
        const std::vector<Xrgb> a = render(*software, frame, scene.detections);
        const std::vector<Xrgb> b = render(*gl, frame, scene.detections);
        long sceneChanged = 0;
        for (std::size_t i = 0; i < a.size(); ++i) sceneChanged += a[i] != background[i];
        EXPECT_GT(sceneChanged, 1000) << name;
        const Agreement agreement = compare(a, b);
        EXPECT_LE(agreement.beyond, agreement.total / 200) << name << ": worst " << agreement.worst;
        EXPECT_GE(agreement.exact, agreement.total * 9 / 10) << name;
        std::cout << "golden scene over " << name << " video: " << agreement.exact << " of "
                  << agreement.total << " pixels identical, " << agreement.beyond
                  << " beyond 3, worst " << agreement.worst << "\n";
    }
}

TEST(Golden, BackendNamesAreListed) {
    const auto names = compositorBackends();
    ASSERT_FALSE(names.empty());
    EXPECT_EQ(names.front(), "software");
}

}  // namespace
}  // namespace marq::gfx
