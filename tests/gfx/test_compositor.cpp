#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "marq/base/error.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/marker_content.h"
#include "paint/font.h"
#include "paint/raster.h"
#include "support/alloc_counter.h"

// ---- helpers ---------------------------------------------------------------

namespace marq::gfx {
namespace {

constexpr Xrgb kGreen = rgb(0x00, 0xFF, 0x00);
constexpr Xrgb kRed = rgb(0xFF, 0x00, 0x00);
constexpr Xrgb kMagenta = rgb(0xFF, 0x00, 0xFF);
constexpr Xrgb kWhite = rgb(0xFF, 0xFF, 0xFF);
constexpr Xrgb kBlack = rgb(0x00, 0x00, 0x00);

Xrgb gray(std::uint8_t g) { return rgb(g, g, g); }

/// A luminance plane with a stride larger than the width; the padding holds a
/// value that must never show up in the picture.
struct GrayVideo {
    GrayVideo(int w, int h, int padding) : width(w), height(h), stride(w + padding) {
        data.assign(static_cast<std::size_t>(stride) * h, 0xEE);
    }
    void fill(std::uint8_t value) {
        for (int y = 0; y < height; ++y) {
            for (int x = 0; x < width; ++x) at(x, y) = value;
        }
    }
    std::uint8_t& at(int x, int y) { return data[static_cast<std::size_t>(y) * stride + x]; }
    capture::Frame frame() const {
        capture::Frame f;
        f.width = width;
        f.height = height;
        f.format = capture::PixelFormat::Grey;
        f.planes[0] = {data.data(), stride};
        f.planeCount = 1;
        return f;
    }
    int width, height, stride;
    std::vector<std::uint8_t> data;
};

CameraModel testCamera() {
    CameraModel camera;
    camera.width = 640;
    camera.height = 480;
    camera.fx = 500;
    camera.fy = 500;
    camera.cx = 319.5;
    camera.cy = 239.5;
    return camera;
}

/// Marker 0.5 m in front of the camera, face towards it: marker x = camera x,
/// marker y (up) = camera -y (up in the image), marker z (out of the face) =
/// camera -z (towards the camera).
Pose facingPose(double distance) {
    Pose pose;
    pose.R = Vec3(1, -1, -1).asDiagonal();
    pose.t = Vec3(0, 0, distance);
    return pose;
}

Vec2 pinhole(const CameraModel& c, const Vec3& p) {
    return {c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy};
}

long countColor(const FramebufferView& fb, Xrgb color) {
    long n = 0;
    for (int y = 0; y < fb.height; ++y) {
        for (int x = 0; x < fb.width; ++x) n += fb.at(x, y) == color;
    }
    return n;
}

std::vector<Xrgb> snapshot(const FramebufferView& fb) {
    std::vector<Xrgb> out;
    for (int y = 0; y < fb.height; ++y) {
        for (int x = 0; x < fb.width; ++x) out.push_back(fb.at(x, y));
    }
    return out;
}

std::unique_ptr<Compositor> makeCompositor(int w, int h,
                                           std::optional<CameraModel> camera = std::nullopt) {
    CompositorConfig config;
    config.width = w;
    config.height = h;
    config.camera = camera;
    return createCompositor(config);
}

/// The frame loop's content steps: cubes of the marker size as a draw list,
/// the overlay as rectangles on a picture of the frame's size.
void drawCubes(Compositor& compositor, std::span<const Detection> detections, double markerSizeM) {
    const MarkerScene cubes(markerSizeM);
    DrawList list;
    cubes.build(detections, list);
    compositor.drawMeshes(list);
}

void drawOverlay(Compositor& compositor, const capture::Frame& frame,
                 std::span<const Detection> detections) {
    RectList overlay(frame.width, frame.height);
    drawMarkerOverlay(overlay, detections);
    compositor.drawRects(overlay);
}

Detection squareDetection(int id, const Vec2& bottomLeft, double edge) {
    Detection d;
    d.id = id;
    // Image y grows downwards, so the marker's top edge has the smaller y.
    d.corners = {bottomLeft, bottomLeft + Vec2(edge, 0), bottomLeft + Vec2(edge, -edge),
                 bottomLeft + Vec2(0, -edge)};
    return d;
}

template <typename F>
std::string errorMessage(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "(no marq::Error thrown)";
}

// ---- factory and validation -------------------------------------------------

TEST(Compositor, UnknownBackendNamesTheKnownOnes) {
    CompositorConfig config;
    config.backend = "opengl";
    config.width = 64;
    config.height = 48;
    const std::string message = errorMessage([&] { createCompositor(config); });
    EXPECT_NE(message.find("opengl"), std::string::npos) << message;
    EXPECT_NE(message.find("software"), std::string::npos) << message;
}

TEST(Compositor, RejectsNonPositiveSize) {
    for (const auto& size : {std::pair{0, 48}, std::pair{64, 0}, std::pair{-1, 48}}) {
        const int w = size.first;
        const int h = size.second;
        const std::string message = errorMessage([&] { makeCompositor(w, h); });
        EXPECT_NE(message.find(std::to_string(w) + "x" + std::to_string(h)), std::string::npos)
            << message;
    }
}

TEST(Compositor, VideoSizeMismatchIsAnError) {
    auto compositor = makeCompositor(640, 480);
    GrayVideo video(320, 240, 0);
    const std::string message = errorMessage([&] { compositor->drawVideo(video.frame()); });
    EXPECT_NE(message.find("video is 320x240, compositor is 640x480"), std::string::npos)
        << message;
}

// ---- video -------------------------------------------------------------------

TEST(Compositor, VideoBackgroundIsGrayOfLumaWithPaddedStride) {
    GrayVideo video(61, 37, 19);
    for (int y = 0; y < video.height; ++y) {
        for (int x = 0; x < video.width; ++x) {
            video.at(x, y) = static_cast<std::uint8_t>((x * 7 + y * 13) & 0xFF);
        }
    }
    auto compositor = makeCompositor(61, 37);
    compositor->drawVideo(video.frame());
    const FramebufferView fb = compositor->finish();
    ASSERT_EQ(fb.width, 61);
    ASSERT_EQ(fb.height, 37);
    for (int y = 0; y < video.height; ++y) {
        for (int x = 0; x < video.width; ++x) {
            ASSERT_EQ(fb.at(x, y), gray(video.at(x, y))) << "at " << x << "," << y;
        }
    }
    EXPECT_EQ(fb.at(0, 0), 0u);
    EXPECT_EQ(fb.at(60, 36), gray(static_cast<std::uint8_t>((60 * 7 + 36 * 13) & 0xFF)));
}

// ---- overlay -------------------------------------------------------------------

TEST(Compositor, OverlayCornersOutlineAndOrientation) {
    GrayVideo video(160, 120, 8);
    video.fill(100);
    auto compositor = makeCompositor(160, 120);
    Detection d = squareDetection(7, {20, 80}, 60);
    d.corners[2] = {80.4, 19.6};  // rounds to (80, 20)
    compositor->drawVideo(video.frame());
    drawOverlay(*compositor, video.frame(), {&d, 1});
    const FramebufferView fb = compositor->finish();

    EXPECT_EQ(fb.at(20, 80), kMagenta);  // corner 0, bottom-left
    EXPECT_EQ(fb.at(80, 80), kRed);
    EXPECT_EQ(fb.at(80, 20), kRed);
    EXPECT_EQ(fb.at(20, 20), kRed);
    // 5x5 dots: two pixels either side of the corner, not three.
    EXPECT_EQ(fb.at(18, 82), kMagenta);
    EXPECT_EQ(fb.at(22, 78), kMagenta);
    EXPECT_EQ(fb.at(23, 77), gray(100));
    EXPECT_EQ(fb.at(78, 78), kRed);
    EXPECT_EQ(fb.at(77, 77), gray(100));
    // Edge midpoints are outline.
    EXPECT_EQ(fb.at(50, 80), kGreen);
    EXPECT_EQ(fb.at(80, 50), kGreen);
    EXPECT_EQ(fb.at(50, 20), kGreen);
    EXPECT_EQ(fb.at(20, 50), kGreen);
    // 2 px thick.
    EXPECT_EQ(fb.at(50, 81), kGreen);
    EXPECT_EQ(fb.at(50, 82), gray(100));
    EXPECT_EQ(fb.at(50, 79), gray(100));
}

TEST(Compositor, OverlayLabelIsTheIdInWhiteWithShadow) {
    GrayVideo video(160, 120, 0);
    video.fill(100);
    auto compositor = makeCompositor(160, 120);
    const Detection d = squareDetection(7, {20, 80}, 60);
    compositor->drawVideo(video.frame());
    drawOverlay(*compositor, video.frame(), {&d, 1});
    const FramebufferView fb = compositor->finish();

    // The label is drawn last, so every set font pixel is white.
    const std::string label = "36h11:7";
    long fontPixels = 0;
    for (char c : label) {
        for (int r = 0; r < font::kGlyphHeight; ++r) {
            for (int col = 0; col < font::kGlyphWidth; ++col)
                fontPixels += font::glyphPixel(c, col, r);
        }
    }
    const long white = countColor(fb, kWhite);
    // Scale 1 or 2 depending on how much fits; either way whole glyphs.
    EXPECT_TRUE(white == fontPixels || white == 4 * fontPixels) << white << " vs " << fontPixels;
    EXPECT_GT(countColor(fb, kBlack), 0);
    // Near the marker centre, inside the outline.
    for (int y = 0; y < fb.height; ++y) {
        for (int x = 0; x < fb.width; ++x) {
            if (fb.at(x, y) == kWhite || fb.at(x, y) == kBlack) {
                EXPECT_TRUE(x > 22 && x < 78 && y > 22 && y < 78) << x << "," << y;
            }
        }
    }
}

TEST(Compositor, CornersFarOutsideAreClipped) {
    GrayVideo video(320, 240, 0);
    video.fill(100);
    auto compositor = makeCompositor(320, 240);
    std::array<Detection, 2> ds;
    ds[0].id = 1;
    ds[0].corners = {Vec2(-1e6, -1e6), Vec2(1e6, 1e6), Vec2(1e6, -1e6), Vec2(-1e6, 1e6)};
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    ds[1].id = 2;
    ds[1].corners = {Vec2(nan, 10), Vec2(inf, -inf), Vec2(1e300, 5), Vec2(10, 10)};
    compositor->drawVideo(video.frame());
    drawOverlay(*compositor, video.frame(), ds);
    const FramebufferView fb = compositor->finish();
    // The first edge is the image diagonal y = x.
    EXPECT_EQ(fb.at(100, 100), kGreen);
    EXPECT_EQ(fb.at(200, 200), kGreen);
    EXPECT_EQ(fb.at(200, 100), gray(100));
}

// ---- scene ---------------------------------------------------------------------

TEST(Compositor, CubeStandsOnTheMarkerTowardsTheCamera) {
    const CameraModel camera = testCamera();
    const double size = 0.1;
    GrayVideo video(640, 480, 0);
    video.fill(50);
    auto compositor = makeCompositor(640, 480, camera);
    Detection d;
    d.id = 3;
    d.hasPose = true;
    d.markerToCamera = facingPose(0.5);
    compositor->drawVideo(video.frame());
    drawCubes(*compositor, {&d, 1}, size);
    const FramebufferView fb = compositor->finish();

    // Seen straight on, only the top face (0.4 m away, nearer than the
    // marker) faces the camera: a square of +-62.5 px around the centre.
    const auto base = markerCornersInMarkerFrame(size);
    const Vec2 topLeft = pinhole(camera, d.markerToCamera.apply(base[3] + Vec3(0, 0, size)));
    EXPECT_NEAR(topLeft.x(), 257.0, 1e-9);
    EXPECT_NEAR(topLeft.y(), 177.0, 1e-9);
    EXPECT_NE(fb.at(260, 180), gray(50));
    EXPECT_NE(fb.at(378, 298), gray(50));
    EXPECT_EQ(fb.at(254, 180), gray(50));
    EXPECT_EQ(fb.at(260, 174), gray(50));
    EXPECT_EQ(fb.at(384, 298), gray(50));
    // Lambert with the scene's light: n = camera -z, l = (-0.3,-0.5,-0.8)/|.|.
    const double light = 0.25 + 0.75 * 0.8 / std::sqrt(0.09 + 0.25 + 0.64);
    // Texel (0,0) (a white checker cell) is at the face's top-left; tint of
    // id 3 is (0.9, 0.3, 0.7).
    const Xrgb texel = fb.at(262, 182);
    EXPECT_NEAR(static_cast<int>((texel >> 16) & 0xFF), 0.9 * light * 255, 2);
    EXPECT_NEAR(static_cast<int>((texel >> 8) & 0xFF), 0.3 * light * 255, 2);
    EXPECT_NEAR(static_cast<int>(texel & 0xFF), 0.7 * light * 255, 2);
    // The next checker cell to the right is the grey one (0xA0 / 255).
    const Xrgb grey = fb.at(262 + 16, 182);
    EXPECT_NEAR(static_cast<int>((grey >> 16) & 0xFF), 0.9 * light * 160, 2);
}

TEST(Compositor, NearerCubeHidesFartherWhateverTheOrder) {
    GrayVideo video(320, 240, 0);
    video.fill(50);
    CameraModel camera = testCamera().scaledTo(320, 240);
    std::array<Detection, 2> ds;
    ds[0].id = 0;
    ds[0].hasPose = true;
    ds[0].markerToCamera = facingPose(0.6);
    ds[1].id = 1;
    ds[1].hasPose = true;
    ds[1].markerToCamera = facingPose(0.4);
    ds[1].markerToCamera.t.x() = 0.03;
    auto forward = makeCompositor(320, 240, camera);
    auto backward = makeCompositor(320, 240, camera);
    std::array<Detection, 2> reversed{ds[1], ds[0]};
    forward->drawVideo(video.frame());
    drawCubes(*forward, ds, 0.08);
    backward->drawVideo(video.frame());
    drawCubes(*backward, reversed, 0.08);
    EXPECT_EQ(snapshot(forward->finish()), snapshot(backward->finish()));
    // The centre pixel shows the nearer cube's tint (id 1: blue-ish).
    const Xrgb centre = forward->finish().at(160, 120);
    EXPECT_GT(centre & 0xFF, (centre >> 16) & 0xFF);
}

TEST(Compositor, SceneNeedsCameraSizeAndPose) {
    GrayVideo video(640, 480, 0);
    video.fill(50);
    Detection posed;
    posed.hasPose = true;
    posed.markerToCamera = facingPose(0.5);
    Detection unposed = posed;
    unposed.hasPose = false;
    Detection behind = posed;
    behind.markerToCamera.t = Vec3(0, 0, -0.5);
    Detection straddling = posed;  // the top face is behind the camera
    straddling.markerToCamera.t = Vec3(0, 0, 0.08);

    const auto drawn = [&](std::unique_ptr<Compositor> c, const Detection& d, double size) {
        c->drawVideo(video.frame());
        drawCubes(*c, {&d, 1}, size);
        return 640L * 480L - countColor(c->finish(), gray(50));
    };
    EXPECT_GT(drawn(makeCompositor(640, 480, testCamera()), posed, 0.1), 0);
    EXPECT_EQ(drawn(makeCompositor(640, 480, std::nullopt), posed, 0.1), 0);
    EXPECT_EQ(drawn(makeCompositor(640, 480, testCamera()), posed, 0.0), 0);
    EXPECT_EQ(drawn(makeCompositor(640, 480, testCamera()), unposed, 0.1), 0);
    EXPECT_EQ(drawn(makeCompositor(640, 480, testCamera()), behind, 0.1), 0);
    // Clipped at the near plane: the part in front of the camera is drawn
    // (here the sides, seen from inside the cube's footprint, are culled and
    // the marker-side face is seen from inside: nothing but no crash).
    (void)drawn(makeCompositor(640, 480, testCamera()), straddling, 0.1);
}

TEST(Compositor, CameraCalibratedAtOtherSizeIsScaledToOutput) {
    CameraModel big = testCamera();
    big.width = 1280;
    big.height = 960;
    big.fx = 1000;
    big.fy = 1000;
    big.cx = 639.5;
    big.cy = 479.5;
    GrayVideo video(640, 480, 0);
    video.fill(50);
    Detection d;
    d.hasPose = true;
    d.markerToCamera = facingPose(0.5);
    auto a = makeCompositor(640, 480, big);
    auto b = makeCompositor(640, 480, big.scaledTo(640, 480));
    for (auto* c : {a.get(), b.get()}) {
        c->drawVideo(video.frame());
        drawCubes(*c, {&d, 1}, 0.1);
    }
    EXPECT_EQ(snapshot(a->finish()), snapshot(b->finish()));
}

// ---- no allocation per frame ---------------------------------------------------

TEST(Compositor, FramesDoNotAllocate) {
    GrayVideo video(640, 480, 32);
    video.fill(80);
    auto compositor = makeCompositor(640, 480, testCamera());
    std::vector<Detection> detections;
    for (int i = 0; i < 3; ++i) {
        Detection d = squareDetection(100 + i, {100.0 + 150 * i, 300}, 90);
        d.hasPose = true;
        d.markerToCamera = facingPose(0.5 + 0.2 * i);
        detections.push_back(d);
    }
    const capture::Frame frame = video.frame();
    // The content is built every frame, as the frame loop does, into lists
    // made once.
    const MarkerScene cubes(0.1);
    DrawList cubeList;
    cubes.build(detections, cubeList);  // reserves the cubes' capacity, once
    RectList overlay;
    long allocations = 0;
    test::startCountingAllocations();
    for (int i = 0; i < 50; ++i) {
        compositor->drawVideo(frame);
        cubes.build(detections, cubeList);
        compositor->drawMeshes(cubeList);
        overlay.reset(frame.width, frame.height);
        drawMarkerOverlay(overlay, detections);
        compositor->drawRects(overlay);
        (void)compositor->finish();
    }
    allocations = test::stopCountingAllocations();
    EXPECT_EQ(allocations, 0);
    // The counter itself works.
    test::startCountingAllocations();
    void* probe = ::operator new(16);
    allocations = test::stopCountingAllocations();
    ::operator delete(probe);
    EXPECT_EQ(allocations, 1);
}

// ---- raster --------------------------------------------------------------------

struct PaddedBuffer {
    static constexpr Xrgb kSentinel = 0xDEADBEEF;
    PaddedBuffer(int w, int h, int extraStride, int guardRows)
        : guard(guardRows),
          memory(static_cast<std::size_t>(w + extraStride) * (h + 2 * guardRows), kSentinel) {
        view = {memory.data() + static_cast<std::size_t>(guardRows) * (w + extraStride), w, h,
                w + extraStride};
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) view.at(x, y) = 0;
        }
    }
    /// Number of sentinel words that were overwritten.
    long damagedGuard() const {
        long n = 0;
        const int stride = view.stridePixels;
        const int rows = view.height + 2 * guard;
        for (int r = 0; r < rows; ++r) {
            for (int x = 0; x < stride; ++x) {
                const bool inPicture = r >= guard && r < guard + view.height && x < view.width;
                if (!inPicture && memory[static_cast<std::size_t>(r) * stride + x] != kSentinel)
                    ++n;
            }
        }
        return n;
    }
    int guard;
    std::vector<Xrgb> memory;
    FramebufferView view;
};

TEST(Raster, LinesFarOutsideStayInsideTheFramebuffer) {
    PaddedBuffer buffer(40, 30, 9, 4);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    const std::vector<Vec2> points = {
        {-1e6, -1e6}, {1e6, -1e6},  {1e6, 1e6},   {-1e6, 1e6},  {-1e6, 15.0}, {1e6, 15.0},
        {20.0, -1e6}, {20.0, 1e6},  {-0.5, -0.5}, {39.5, 29.5}, {0.0, 0.0},   {39.0, 29.0},
        {-3.0, -3.0}, {42.0, 31.0}, {-1.0, 29.0}, {40.0, 0.0},  {1e300, 1.0}, {-1e300, 1e300},
        {nan, 5.0},   {5.0, inf},   {1e15, 3.0},  {-2e9, 2e9}};
    for (const Vec2& a : points) {
        for (const Vec2& b : points) {
            for (int t = 0; t <= 4; ++t) raster::drawLine(buffer.view, a, b, 0x123456, t);
        }
        raster::fillSquare(buffer.view, a, 5, 0x654321);
        // Text takes pixel ints: NaN has none (its cast is undefined), so 0.
        const auto pixel = [](double v) {
            return std::isnan(v) ? 0 : static_cast<int>(std::clamp(v, -1e9, 1e9));
        };
        font::drawText(buffer.view, pixel(a.x()), pixel(a.y()), "36h11:7", 0xABCDEF, 3);
    }
    // Rectangles and text just beside each edge, partly and wholly outside.
    for (const int o : {-50, -41, -7, -5, -3, -1, 0, 25, 29, 35, 39, 40, 45}) {
        for (const int q : {-50, -7, -3, 0, 28, 29, 30, 33}) {
            raster::fillRect(buffer.view, o, q, 2, 2, 0x222222);
            raster::fillRect(buffer.view, q, o, 3, 1, 0x222222);
            raster::fillSquare(buffer.view, Vec2(o, q), 5, 0x333333);
            font::drawText(buffer.view, o, q, "36h11:7", 0x444444, 2);
        }
    }
    raster::fillRect(buffer.view, -5, -5, 100, 100, 0x111111);
    raster::fillRect(buffer.view, std::numeric_limits<int>::max() - 2, 0, 10, 10, 0x111111);
    raster::fillRect(buffer.view, 0, std::numeric_limits<int>::min(), 10, 10, 0x111111);
    EXPECT_EQ(buffer.damagedGuard(), 0);
    EXPECT_EQ(buffer.view.at(0, 0), 0x111111u);
    EXPECT_EQ(buffer.view.at(39, 29), 0x111111u);
}

TEST(Raster, ClippedLinesKeepTheirVisiblePart) {
    PaddedBuffer buffer(40, 30, 9, 4);
    raster::drawLine(buffer.view, {-1e6, 15}, {1e6, 15}, 0x123456, 1);
    raster::drawLine(buffer.view, {20, -1e6}, {20, 1e6}, 0x654321, 1);
    raster::drawLine(buffer.view, {-1e6, -1e6}, {1e6, 1e6}, 0xABCDEF, 1);
    for (int x = 0; x < 40; ++x) {
        if (x != 20 && x != 15) {
            EXPECT_EQ(buffer.view.at(x, 15), 0x123456u) << x;
        }
    }
    for (int y = 0; y < 30; ++y) {
        if (y != 20) {
            EXPECT_EQ(buffer.view.at(20, y), 0x654321u) << y;
        }
    }
    for (int i = 0; i < 30; ++i) EXPECT_EQ(buffer.view.at(i, i), 0xABCDEFu) << i;
    EXPECT_EQ(buffer.damagedGuard(), 0);
}

TEST(Raster, ThicknessSpansTheMinorAxis) {
    MemoryFramebuffer memory(32, 32);
    const FramebufferView fb = memory.view();
    raster::drawLine(fb, {2, 5}, {10, 5}, 1, 1);
    raster::drawLine(fb, {2, 10}, {10, 10}, 2, 2);
    raster::drawLine(fb, {2, 20}, {10, 20}, 3, 3);
    raster::drawLine(fb, {20, 2}, {20, 9}, 4, 2);
    EXPECT_EQ(countColor(fb, 1), 9);
    EXPECT_EQ(countColor(fb, 2), 18);
    EXPECT_EQ(countColor(fb, 3), 27);
    EXPECT_EQ(countColor(fb, 4), 16);
    for (int x = 2; x <= 10; ++x) {
        EXPECT_EQ(fb.at(x, 5), 1u);
        EXPECT_EQ(fb.at(x, 10), 2u);
        EXPECT_EQ(fb.at(x, 11), 2u);
        EXPECT_EQ(fb.at(x, 19), 3u);
        EXPECT_EQ(fb.at(x, 21), 3u);
    }
    EXPECT_EQ(fb.at(21, 5), 4u);
    // A single-point line is a dot.
    raster::drawLine(fb, {30, 30}, {30, 30}, 5, 1);
    EXPECT_EQ(fb.at(30, 30), 5u);
}

// ---- font ----------------------------------------------------------------------

TEST(Font, DigitOneRendersItsStem) {
    // '1' is "..#.." on top: column 2 of row 0 set, column 0 clear.
    ASSERT_TRUE(font::glyphPixel('1', 2, 0));
    ASSERT_FALSE(font::glyphPixel('1', 0, 0));
    MemoryFramebuffer memory(40, 30);
    const FramebufferView fb = memory.view();
    font::drawText(fb, 3, 4, "1", kWhite, 1);
    EXPECT_EQ(fb.at(3 + 2, 4), kWhite);
    EXPECT_EQ(fb.at(3, 4), 0u);
    for (int y = 4; y < 4 + 7; ++y) EXPECT_EQ(fb.at(3 + 2, y), kWhite) << y;

    MemoryFramebuffer memory2(40, 30);
    const FramebufferView fb2 = memory2.view();
    font::drawText(fb2, 10, 2, "71", kWhite, 2);
    // Second character starts one advance (6 px, scaled) to the right.
    const int x1 = 10 + font::kAdvance * 2;
    for (int dy = 0; dy < 2; ++dy) {
        for (int dx = 0; dx < 2; ++dx) EXPECT_EQ(fb2.at(x1 + 4 + dx, 2 + dy), kWhite);
    }
    EXPECT_EQ(fb2.at(x1, 2), 0u);
    EXPECT_EQ(font::textWidth("71", 2), (2 * 6 - 1) * 2);
}

TEST(Font, CoversLabelCharactersWithDistinctGlyphs) {
    const std::string chars = "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ#:.-";
    std::set<std::vector<bool>> seen;
    for (char c : chars) {
        EXPECT_TRUE(font::hasGlyph(c)) << c;
        std::vector<bool> bits;
        for (int r = 0; r < font::kGlyphHeight; ++r) {
            for (int col = 0; col < font::kGlyphWidth; ++col)
                bits.push_back(font::glyphPixel(c, col, r));
        }
        EXPECT_NE(std::count(bits.begin(), bits.end(), true), 0) << c;
        EXPECT_TRUE(seen.insert(bits).second) << "glyph '" << c << "' duplicates another";
    }
    EXPECT_TRUE(font::hasGlyph(' '));
    for (int r = 0; r < font::kGlyphHeight; ++r) {
        for (int col = 0; col < font::kGlyphWidth; ++col)
            EXPECT_FALSE(font::glyphPixel(' ', col, r));
    }
    // Unknown characters fall back to '?'.
    EXPECT_FALSE(font::hasGlyph('~'));
    EXPECT_FALSE(font::hasGlyph('\xC3'));
    for (int r = 0; r < font::kGlyphHeight; ++r) {
        for (int col = 0; col < font::kGlyphWidth; ++col) {
            EXPECT_EQ(font::glyphPixel('~', col, r), font::glyphPixel('?', col, r));
        }
    }
}

}  // namespace
}  // namespace marq::gfx
