// The undistortion table: accuracy against the iterative inverse, the disk
// cache (valid, stale, corrupt, rebuilt), and the marq tracker's poses
// through it.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "marq/track/tracker.h"
#include "marq/track/undistortion_map.h"
#include "support/alloc_counter.h"

namespace {

using marq::CameraModel;
using marq::Vec2;
using marq::track::UndistortionMap;

/// ARToolKitPlus's PGR 2.5 mm lens at 320x240: strong barrel distortion.
CameraModel wideLens() {
    CameraModel c;
    c.width = 320;
    c.height = 240;
    c.cx = 129.6894;
    c.cy = 106.73105;
    c.fx = 246.18505;
    c.fy = 246.62955;
    c.distortion = {-0.41862, 0.17914, -0.00024758, 0.0025837, 0, 0, 0, 0};
    return c;
}

/// A common 640x480 webcam-like lens.
CameraModel mildLens() {
    CameraModel c{640, 480, 610, 612, 322.4, 236.9, {-0.12, 0.08, 0.0007, -0.0004, -0.02, 0, 0, 0}};
    return c;
}

double worstErrorOverImage(const CameraModel& camera, const UndistortionMap& map) {
    double worst = 0;
    // Every pixel at quarter-pixel offsets (corners are sub-pixel).
    for (double y = -0.5; y <= camera.height - 0.5; y += 0.25) {
        for (double x = -0.5; x <= camera.width - 0.5; x += 0.25) {
            const Vec2 n = camera.pixelToNormalized({x, y});
            const Vec2 exact(camera.fx * n.x() + camera.cx, camera.fy * n.y() + camera.cy);
            worst = std::max(worst, (map.ideal({x, y}) - exact).norm());
        }
    }
    return worst;
}

TEST(UndistortionMap, MatchesTheIterativeUndistortionWithinAHundredthOfAPixel) {
    for (const CameraModel& camera : {wideLens(), mildLens()}) {
        const UndistortionMap map = UndistortionMap::build(camera);
        const double worst = worstErrorOverImage(camera, map);
        std::printf("%dx%d k1 %.2f: grid step %d px, worst %.4f px\n", camera.width, camera.height,
                    camera.distortion[0], map.stepPx(), worst);
        EXPECT_LT(worst, 0.01);
    }
}

struct TempDir {
    std::filesystem::path path;
    TempDir() {
        path = std::filesystem::temp_directory_path() /
               ("marq_test_undistortion_" + std::to_string(::getpid()));
        std::filesystem::remove_all(path);
    }
    ~TempDir() { std::filesystem::remove_all(path); }
};

TEST(UndistortionMap, IsCachedOnDiskAndRebuiltWhenStaleOrCorrupt) {
    const TempDir dir;
    const CameraModel camera = wideLens();
    const UndistortionMap built = UndistortionMap::cached(camera, dir.path / "nested");
    EXPECT_FALSE(built.loadedFromCache());
    const auto file = UndistortionMap::fileFor(camera, dir.path / "nested");
    ASSERT_TRUE(std::filesystem::exists(file));
    // Nothing but the table is left behind (the temporary was renamed).
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path / "nested"),
                            std::filesystem::directory_iterator()),
              1);

    const UndistortionMap loaded = UndistortionMap::cached(camera, dir.path / "nested");
    EXPECT_TRUE(loaded.loadedFromCache());
    for (const Vec2& p : {Vec2(0, 0), Vec2(319, 239), Vec2(141.3, 170.6)})
        EXPECT_EQ(loaded.ideal(p), built.ideal(p));

    // Another calibration or size: another key and file.
    CameraModel other = camera;
    other.distortion[0] = -0.40;
    EXPECT_NE(UndistortionMap::keyOf(other), UndistortionMap::keyOf(camera));
    other = camera;
    other.width = 321;
    EXPECT_NE(UndistortionMap::fileFor(other, dir.path),
              UndistortionMap::fileFor(camera, dir.path));

    auto corruptAndReload = [&](std::streamoff offset, char value) {
        {
            std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
            f.seekp(offset);
            f.put(value);
        }
        const UndistortionMap again = UndistortionMap::cached(camera, dir.path / "nested");
        EXPECT_FALSE(again.loadedFromCache()) << "offset " << offset;
        EXPECT_EQ(again.ideal({100.25, 50.5}), built.ideal({100.25, 50.5}));
        // ... and the rebuilt table was written back, valid.
        EXPECT_TRUE(UndistortionMap::cached(camera, dir.path / "nested").loadedFromCache());
    };
    corruptAndReload(0, 'X');                                                  // magic
    corruptAndReload(8, 9);                                                    // version
    corruptAndReload(32, 1);                                                   // key
    corruptAndReload(20, 7);                                                   // width
    corruptAndReload(48 + 4000, 0x55);                                         // a node: checksum
    std::filesystem::resize_file(file, std::filesystem::file_size(file) - 4);  // truncated
    EXPECT_FALSE(UndistortionMap::cached(camera, dir.path / "nested").loadedFromCache());
    EXPECT_TRUE(UndistortionMap::cached(camera, dir.path / "nested").loadedFromCache());
}

TEST(UndistortionMap, UnwritableDirectoryStillGivesATable) {
    const CameraModel camera = mildLens();
    const UndistortionMap map = UndistortionMap::cached(camera, "/proc/marq-cannot-be-here");
    EXPECT_FALSE(map.loadedFromCache());
    EXPECT_LT(worstErrorOverImage(camera, map), 0.01);
}

TEST(UndistortionMap, DefaultDirectoryFollowsSystemdThenXdg) {
    const char* saved = std::getenv("CACHE_DIRECTORY");
    const std::string savedValue = saved ? saved : "";
    ::setenv("CACHE_DIRECTORY", "/var/cache/marq", 1);
    EXPECT_EQ(UndistortionMap::defaultCacheDirectory(), "/var/cache/marq");
    ::unsetenv("CACHE_DIRECTORY");
    ::setenv("XDG_CACHE_HOME", "/tmp/xdg", 1);
    EXPECT_EQ(UndistortionMap::defaultCacheDirectory(), "/tmp/xdg/marq");
    if (saved) ::setenv("CACHE_DIRECTORY", savedValue.c_str(), 1);
}

TEST(UndistortionMap, MarqPosesThroughTheTableMatchTheIterativeOnes) {
    std::ifstream in(
        std::filesystem::path(MARQ_SHARED_TESTDATA) /
            "peers/artkp/artoolkitplus_samples/image_320_240_8_marker_id_simple_nr031.raw",
        std::ios::binary);
    if (!in) GTEST_SKIP() << "ARToolKitPlus samples not present";
    std::vector<std::uint8_t> luma(320 * 240);
    in.read(reinterpret_cast<char*>(luma.data()), static_cast<std::streamsize>(luma.size()));
    const TempDir dir;
    marq::track::TrackerConfig config;
    config.families = {marq::track::MarkerFamily::ArtkSimple};
    config.camera = wideLens();
    config.markerSizeM = 0.08;
    auto iterative = marq::track::createTracker(config);
    config.undistortionLut = true;
    config.undistortionCacheDirectory = dir.path.string();
    auto table = marq::track::createTracker(config);
    EXPECT_TRUE(std::filesystem::exists(UndistortionMap::fileFor(wideLens(), dir.path)));
    const marq::track::LumaView view{luma.data(), 320, 240, 320, 1};
    const auto a = iterative->detect(view);
    ASSERT_EQ(a.size(), 1u);
    ASSERT_TRUE(a[0].hasPose);
    const auto expected = a[0];
    table->detect(view);
    marq::test::startCountingAllocations();
    const auto b = table->detect(view);
    EXPECT_EQ(marq::test::stopCountingAllocations(), 0);
    ASSERT_EQ(b.size(), 1u);
    ASSERT_TRUE(b[0].hasPose);
    EXPECT_EQ(b[0].id, 31);
    // Corners move by < 0.01 px through the table: the pose by far less
    // than its own noise.
    EXPECT_LT((b[0].markerToCamera.t - expected.markerToCamera.t).norm(),
              1e-3 * expected.markerToCamera.t.norm());
    EXPECT_LT((b[0].markerToCamera.R - expected.markerToCamera.R).norm(), 1e-3);
    EXPECT_NEAR(b[0].reprojectionErrorPx, expected.reprojectionErrorPx, 0.01);
}

}  // namespace
