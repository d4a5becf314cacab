#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "marq/base/camera_model.h"
#include "marq/base/error.h"

namespace marq {
namespace {

// A 640x480 webcam with the barrel distortion typical of cheap wide lenses.
CameraModel webcam() {
    CameraModel cam;
    cam.width = 640;
    cam.height = 480;
    cam.fx = 800.0;
    cam.fy = 810.0;
    cam.cx = 320.0;
    cam.cy = 240.0;
    cam.distortion = {-0.28, 0.07, 1e-3, -5e-4, 0.0, 0.0, 0.0, 0.0};
    return cam;
}

CameraModel pinhole() {
    CameraModel cam = webcam();
    cam.distortion = {};
    return cam;
}

TEST(CameraModel, HasDistortionOnlyWithANonZeroCoefficient) {
    CameraModel cam = pinhole();
    EXPECT_FALSE(cam.hasDistortion());
    cam.distortion[7] = 1e-6;
    EXPECT_TRUE(cam.hasDistortion());
    EXPECT_TRUE(webcam().hasDistortion());
}

TEST(CameraModel, ProjectsPinholePoint) {
    const auto pixel = pinhole().project(Vec3{0.5, -0.25, 2.5});
    ASSERT_TRUE(pixel.has_value());
    EXPECT_DOUBLE_EQ(pixel->x(), 800.0 * 0.2 + 320.0);
    EXPECT_DOUBLE_EQ(pixel->y(), 810.0 * -0.1 + 240.0);
}

TEST(CameraModel, ProjectsWithDistortionAsComputedByHand) {
    // x = 0.1, y = -0.05, r2 = 0.0125:
    //   radial = 1 - 0.28 r2 + 0.07 r2^2 = 0.9965109375
    //   x' = 0.1 radial + 2 p1 x y + p2 (r2 + 2x^2) = 0.09962484375
    //   y' = -0.05 radial + p1 (r2 + 2y^2) + 2 p2 x y = -0.049803046875
    const auto pixel = webcam().project(Vec3{0.2, -0.1, 2.0});
    ASSERT_TRUE(pixel.has_value());
    EXPECT_NEAR(pixel->x(), 399.699875, 1e-9);
    EXPECT_NEAR(pixel->y(), 199.65953203125, 1e-9);
}

TEST(CameraModel, ProjectsRationalModelLikeOpenCv) {
    CameraModel cam = pinhole();
    cam.distortion = {0.1, 0.0, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0};
    // r2 = 0.25: radial = (1 + 0.1 r2) / (1 + 0.2 r2) = 1.025 / 1.05
    const Vec2 d = cam.distortNormalized(Vec2{0.3, 0.4});
    EXPECT_NEAR(d.x(), 0.3 * 1.025 / 1.05, 1e-15);
    EXPECT_NEAR(d.y(), 0.4 * 1.025 / 1.05, 1e-15);
}

TEST(CameraModel, ProjectsPrincipalRayToPrincipalPoint) {
    const auto pixel = webcam().project(Vec3{0.0, 0.0, 3.0});
    ASSERT_TRUE(pixel.has_value());
    EXPECT_EQ(*pixel, Vec2(320.0, 240.0));
}

TEST(CameraModel, DoesNotProjectPointsOnOrBehindTheCameraPlane) {
    const CameraModel cam = webcam();
    EXPECT_FALSE(cam.project(Vec3{0.1, 0.1, 0.0}).has_value());
    EXPECT_FALSE(cam.project(Vec3{0.1, 0.1, -1.0}).has_value());
    EXPECT_FALSE(cam.project(Vec3{0.1, 0.1, 1e-9}).has_value());
    EXPECT_FALSE(cam.project(Vec3{0.0, 0.0, std::nan("")}).has_value());
    EXPECT_TRUE(cam.project(Vec3{0.1, 0.1, 1e-6}).has_value());
}

TEST(CameraModel, UndistortInvertsDistortOverTheImage) {
    const CameraModel cam = webcam();
    // Beyond the image corners (|x| <= 0.4, |y| <= 0.3) to leave some margin.
    double worst = 0.0;
    for (double x = -0.6; x <= 0.6 + 1e-12; x += 0.05) {
        for (double y = -0.45; y <= 0.45 + 1e-12; y += 0.05) {
            const Vec2 p{x, y};
            const Vec2 back = cam.undistortNormalized(cam.distortNormalized(p));
            worst = std::max(worst, (back - p).norm());
        }
    }
    EXPECT_LT(worst, 1e-9);
}

TEST(CameraModel, UndistortInvertsRationalModel) {
    // Coefficients of a real rational-model calibration (opencv_8coeffs.yaml).
    CameraModel cam = pinhole();
    cam.distortion = {1.8391652197093722,     1.5427405731924433,     -4.6516209318839025e-04,
                      6.3186108413276635e-04, 6.7411960946434452e-02, 2.1747298311493282,
                      2.3129864710013490,     4.5139617622125427e-01};
    double worst = 0.0;
    for (double x = -0.55; x <= 0.55 + 1e-12; x += 0.05) {
        for (double y = -0.4; y <= 0.4 + 1e-12; y += 0.05) {
            const Vec2 p{x, y};
            worst = std::max(worst, (cam.undistortNormalized(cam.distortNormalized(p)) - p).norm());
        }
    }
    EXPECT_LT(worst, 1e-9);
}

TEST(CameraModel, PixelRoundTripThroughNormalized) {
    const CameraModel cam = webcam();
    for (const Vec2& pixel : {Vec2{0, 0}, Vec2{639, 0}, Vec2{639, 479}, Vec2{0, 479},
                              Vec2{320, 240}, Vec2{101.25, 377.5}}) {
        const Vec2 back = cam.normalizedToPixel(cam.pixelToNormalized(pixel));
        EXPECT_NEAR(back.x(), pixel.x(), 1e-7) << pixel.transpose();
        EXPECT_NEAR(back.y(), pixel.y(), 1e-7) << pixel.transpose();
    }
}

TEST(CameraModel, PixelToNormalizedMatchesProjectedRay) {
    const CameraModel cam = webcam();
    const Vec3 point{-0.3, 0.2, 1.5};
    const auto pixel = cam.project(point);
    ASSERT_TRUE(pixel.has_value());
    const Vec2 n = cam.pixelToNormalized(*pixel);
    EXPECT_NEAR(n.x(), -0.2, 1e-12);
    EXPECT_NEAR(n.y(), 0.2 / 1.5, 1e-12);
}

TEST(CameraModel, UndistortWithoutDistortionIsIdentity) {
    const CameraModel cam = pinhole();
    const Vec2 p{0.123456789, -0.987654321};
    EXPECT_EQ(cam.undistortNormalized(p), p);
    EXPECT_EQ(cam.distortNormalized(p), p);
}

TEST(CameraModel, UndistortReturnsInputPastTheFoldOfTheLens) {
    // With k1 = -1 the radial factor is negative for r2 > 1: no inverse exists
    // there and, like OpenCV, the point is returned unchanged, not as NaN.
    CameraModel cam = pinhole();
    cam.distortion[0] = -1.0;
    const Vec2 far{3.0, 2.0};
    EXPECT_EQ(cam.undistortNormalized(far), far);
}

TEST(CameraModel, ScaledToScalesIntrinsicsAboutThePixelEdge) {
    CameraModel cam = webcam();
    cam.cx = 319.5;
    cam.cy = 239.5;
    const CameraModel big = cam.scaledTo(1280, 960);
    EXPECT_EQ(big.width, 1280);
    EXPECT_EQ(big.height, 960);
    EXPECT_DOUBLE_EQ(big.fx, 1600.0);
    EXPECT_DOUBLE_EQ(big.fy, 1620.0);
    // The exact image centre stays the exact image centre.
    EXPECT_DOUBLE_EQ(big.cx, 639.5);
    EXPECT_DOUBLE_EQ(big.cy, 479.5);
    EXPECT_EQ(big.distortion, cam.distortion);

    const CameraModel odd = webcam().scaledTo(320, 180);  // non-uniform
    EXPECT_DOUBLE_EQ(odd.fx, 400.0);
    EXPECT_DOUBLE_EQ(odd.fy, 810.0 * 0.375);
    EXPECT_DOUBLE_EQ(odd.cx, (320.0 + 0.5) * 0.5 - 0.5);
    EXPECT_DOUBLE_EQ(odd.cy, (240.0 + 0.5) * 0.375 - 0.5);
}

TEST(CameraModel, ScaledCameraSeesTheSameSceneInTheScaledImage) {
    // Resampling an image by s maps pixel u to (u + 0.5) s - 0.5 when pixel
    // centres are at integer coordinates.
    const CameraModel cam = webcam();
    const double sx = 1920.0 / 640.0;
    const double sy = 1080.0 / 480.0;
    const CameraModel scaled = cam.scaledTo(1920, 1080);
    for (const Vec3& point : {Vec3{0.2, -0.1, 2.0}, Vec3{-0.5, 0.3, 1.2}, Vec3{0.0, 0.0, 5.0}}) {
        const auto u = cam.project(point);
        const auto v = scaled.project(point);
        ASSERT_TRUE(u && v);
        EXPECT_NEAR(v->x(), (u->x() + 0.5) * sx - 0.5, 1e-9);
        EXPECT_NEAR(v->y(), (u->y() + 0.5) * sy - 0.5, 1e-9);
    }
}

TEST(CameraModel, ScaledToSameSizeIsUnchanged) {
    const CameraModel cam = webcam();
    const CameraModel same = cam.scaledTo(640, 480);
    EXPECT_EQ(same.fx, cam.fx);
    EXPECT_EQ(same.fy, cam.fy);
    EXPECT_EQ(same.cx, cam.cx);
    EXPECT_EQ(same.cy, cam.cy);
}

TEST(CameraModel, ScaledToRejectsMissingOrInvalidSizes) {
    CameraModel noSize = webcam();
    noSize.width = 0;
    noSize.height = 0;
    EXPECT_THROW(noSize.scaledTo(640, 480), Error);
    try {
        noSize.scaledTo(640, 480);
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), testing::HasSubstr("0x0"));
    }
    EXPECT_THROW(webcam().scaledTo(0, 480), Error);
    EXPECT_THROW(webcam().scaledTo(640, -1), Error);
}

}  // namespace
}  // namespace marq
