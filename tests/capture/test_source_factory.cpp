// The capture factory: a source by kind, and clear errors for what it
// cannot open (no file, no device, a backend this build lacks, no camera
// for source.type auto); the camera list it chooses from.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "marq/base/error.h"
#include "marq/capture/camera_list.h"
#include "marq/capture/source_factory.h"
#include "support/scratch_dir.h"

namespace marq::capture {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(SourceFactory, ARecordingNeedsAFile) {
    for (SourceKind kind : {SourceKind::Y4m, SourceKind::Raw}) {
        SourceConfig config;
        config.kind = kind;
        EXPECT_THAT([&] { openSource(config); },
                    ThrowsMessage<Error>(HasSubstr("no video source given")));
    }
}

TEST(SourceFactory, ACameraIsOpenedByItsBackend) {
    SourceConfig config;
    config.kind = SourceKind::V4l2;
    config.camera.device = "/dev/marq-no-such-camera";
    EXPECT_THAT([&] { openSource(config); },
                ThrowsMessage<Error>(HasSubstr("cannot open /dev/marq-no-such-camera")));
}

TEST(SourceFactory, ABackendNotBuiltInSaysHowToGetIt) {
    const std::vector<SourceKind> kinds = availableSourceKinds();
    const bool hasLibcamera =
        std::find(kinds.begin(), kinds.end(), SourceKind::Libcamera) != kinds.end();
#ifdef MARQ_WITH_LIBCAMERA
    EXPECT_TRUE(hasLibcamera);
#else
    EXPECT_FALSE(hasLibcamera);
    SourceConfig config;
    config.kind = SourceKind::Libcamera;
    EXPECT_THAT([&] { openSource(config); },
                ThrowsMessage<Error>(HasSubstr(
                    "source.type libcamera: this build has no libcamera backend (configure "
                    "with MARQ_WITH_LIBCAMERA=ON and libcamera-dev)")));
#endif
    for (SourceKind kind : {SourceKind::Y4m, SourceKind::Raw, SourceKind::V4l2})
        EXPECT_NE(std::find(kinds.begin(), kinds.end(), kind), kinds.end()) << sourceKindName(kind);
}

TEST(SourceFactory, TheDemoIsPutInByTheProgram) {
    SourceConfig config;
    config.kind = SourceKind::Demo;
    EXPECT_THAT([&] { openSource(config); },
                ThrowsMessage<Error>(HasSubstr("source.type demo: the demo video is put in by")));
}

// Nodes that are not V4L2 devices are no cameras; the directory's other
// files are not looked at.
TEST(CameraList, OnlyVideoCaptureNodesAreCameras) {
    const auto dir = marq::testing::scratchDirectory() / "marq-camera-list";
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    EXPECT_TRUE(listV4l2Cameras(dir).empty());
    for (const char* name : {"video0", "video12", "videox", "media0"})
        std::ofstream(dir / name) << "x";
    EXPECT_TRUE(listV4l2Cameras(dir).empty()) << "regular files answer no VIDIOC_QUERYCAP";
    std::filesystem::remove_all(dir);
    EXPECT_TRUE(listV4l2Cameras(dir).empty()) << "a missing directory has no cameras";
}

// On a machine without cameras (the build host) auto says so and how to
// look; with cameras the test has nothing to show.
TEST(SourceFactory, AutoWithoutACameraSaysSo) {
    if (!listCameras().empty()) GTEST_SKIP() << "this machine has cameras";
    SourceConfig config;
    config.kind = SourceKind::Auto;
    EXPECT_THAT([&] { openSource(config); },
                ThrowsMessage<Error>(AllOf(HasSubstr("source.type auto: no camera that can stream"),
                                           HasSubstr("`marq cameras` lists what there is"))));
}

TEST(SourceFactory, RecordingKindFollowsTheExtension) {
    EXPECT_EQ(recordingKind("session.raw"), SourceKind::Raw);
    EXPECT_EQ(recordingKind("demo.y4m"), SourceKind::Y4m);
    EXPECT_EQ(sourceKindName(SourceKind::Libcamera), "libcamera");
}

}  // namespace
}  // namespace marq::capture
