// Pipeline configuration files: every key, and errors that name the line.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "marq/app/config.h"
#include "marq/base/error.h"

namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::filesystem::path writeConfig(const std::string& name, const std::string& text) {
    const auto dir = std::filesystem::path(::testing::TempDir()) / "marq_config";
    std::filesystem::create_directories(dir);
    const auto path = dir / name;
    std::ofstream(path) << text;
    return path;
}

TEST(PipelineConfig, ReadsEveryKey) {
    const auto file = writeConfig("full.yaml",
                                  "source:\n"
                                  "  type: y4m\n"
                                  "  path: videos/demo.y4m\n"
                                  "  pacing: realtime\n"
                                  "  loop: true\n"
                                  "camera:\n"
                                  "  calibration: /etc/marq/camera.yaml\n"
                                  "tracker:\n"
                                  "  backend: apriltag\n"
                                  "  families: [tag36h11]\n"
                                  "  marker_size: 0.05\n"
                                  "  max_bit_errors: 1\n"
                                  "  decimate: 2\n"
                                  "  threads: 2\n"
                                  "compositor:\n"
                                  "  backend: software\n"
                                  "  enabled: false\n"
                                  "stats: out/stats.json\n"
                                  "detections: out/d.jsonl\n"
                                  "max_frames: 10\n"
                                  "log_level: debug\n");
    const auto config = marq::app::loadPipelineConfig(file);
    EXPECT_EQ(config.source.path, file.parent_path() / "videos/demo.y4m");
    EXPECT_EQ(config.source.pacing, marq::capture::Pacing::RealTime);
    EXPECT_TRUE(config.source.loop);
    EXPECT_EQ(config.calibration, std::filesystem::path("/etc/marq/camera.yaml"));
    EXPECT_EQ(config.tracker.markerSizeM, 0.05);
    EXPECT_EQ(config.tracker.maxBitErrors, 1);
    EXPECT_EQ(config.tracker.decimate, 2.0f);
    EXPECT_EQ(config.tracker.threads, 2);
    EXPECT_FALSE(config.compose);
    EXPECT_EQ(config.statsFile, file.parent_path() / "out/stats.json");
    EXPECT_EQ(config.detectionsFile, file.parent_path() / "out/d.jsonl");
    EXPECT_EQ(config.maxFrames, 10);
    EXPECT_EQ(config.logLevel, marq::LogLevel::Debug);
}

TEST(PipelineConfig, ReadsACameraSource) {
    const auto file = writeConfig("camera.yaml",
                                  "source:\n"
                                  "  type: v4l2\n"
                                  "  device: /dev/video2\n"
                                  "  width: 1280\n"
                                  "  height: 720\n"
                                  "  formats: [nv12, yuyv]\n"
                                  "  buffers: 6\n"
                                  "  fps: 30\n"
                                  "  dmabuf: false\n"
                                  "  exposure: 120\n"
                                  "  gain: 4\n"
                                  "  lock_auto_exposure: true\n");
    const auto config = marq::app::loadPipelineConfig(file);
    const auto& v = config.source.v4l2;
    EXPECT_EQ(config.source.type, "v4l2");
    EXPECT_EQ(v.device, std::filesystem::path("/dev/video2"));
    EXPECT_EQ(v.width, 1280);
    EXPECT_EQ(v.height, 720);
    EXPECT_EQ(v.formats, (std::vector<marq::capture::PixelFormat>{
                             marq::capture::PixelFormat::Nv12, marq::capture::PixelFormat::Yuyv}));
    EXPECT_EQ(v.buffers, 6);
    EXPECT_EQ(v.fps, 30);
    EXPECT_FALSE(v.exportDmabuf);
    EXPECT_EQ(v.exposure, 120);
    EXPECT_EQ(v.gain, 4);
    EXPECT_TRUE(v.lockAutoExposure);
}

TEST(PipelineConfig, EmptyFileGivesDefaults) {
    const auto config = marq::app::loadPipelineConfig(writeConfig("empty.yaml", ""));
    EXPECT_TRUE(config.compose);
    EXPECT_FALSE(config.calibration);
    EXPECT_EQ(config.tracker.backend, "marq");
}

TEST(PipelineConfig, V4l2ModeOverrideReplacesTheDriversList) {
    const auto file = writeConfig("modes.yaml",
                                  "source:\n  type: v4l2\n  modes: [1280x720, 640x480]\n"
                                  "  hflip: true\n");
    const auto config = marq::app::loadPipelineConfig(file);
    ASSERT_EQ(config.source.v4l2.modes.size(), 2u);
    EXPECT_EQ(config.source.v4l2.modes[0], (marq::capture::FrameSize{1280, 720}));
    EXPECT_EQ(config.source.v4l2.modes[1], (marq::capture::FrameSize{640, 480}));
    EXPECT_TRUE(config.source.v4l2.horizontalFlip);
}

TEST(PipelineConfig, LibcameraSourceKeys) {
    const auto file = writeConfig("libcamera.yaml",
                                  "source:\n  type: libcamera\n  camera_id: vimc\n  width: 320\n"
                                  "  height: 240\n  formats: [nv12, grey]\n  buffers: 3\n"
                                  "  rotation: 180\n  hflip: true\n  exposure_us: 8000\n"
                                  "  analogue_gain: 2.5\n");
    const auto config = marq::app::loadPipelineConfig(file);
    const auto& lc = config.source.libcamera;
    EXPECT_TRUE(config.source.live());
    EXPECT_EQ(lc.camera, "vimc");
    EXPECT_EQ(lc.width, 320);
    EXPECT_EQ(lc.height, 240);
    EXPECT_EQ(lc.buffers, 3);
    ASSERT_EQ(lc.formats.size(), 2u);
    EXPECT_EQ(lc.formats[0], marq::capture::PixelFormat::Nv12);
    EXPECT_EQ(lc.rotationDegrees, 180);
    EXPECT_TRUE(lc.horizontalFlip);
    EXPECT_FALSE(lc.verticalFlip);
    EXPECT_EQ(lc.exposureUs, 8000);
    EXPECT_FLOAT_EQ(lc.analogueGain.value_or(0), 2.5f);
}

// A quarter turn is not the camera's: the source turns each frame after the
// camera's own flips.
TEST(PipelineConfig, QuarterTurnsGoToTheRotationPass) {
    const auto file = writeConfig("turned.yaml",
                                  "source:\n  type: v4l2\n  device: /dev/video0\n"
                                  "  rotation: 270\n  hflip: true\n");
    const auto config = marq::app::loadPipelineConfig(file);
    EXPECT_EQ(config.source.turnDegrees, 270);
    EXPECT_EQ(config.source.v4l2.rotationDegrees, 0);
    EXPECT_TRUE(config.source.v4l2.horizontalFlip);
    const auto upside = writeConfig("upside.yaml", "source:\n  type: v4l2\n  rotation: 180\n");
    const auto flipped = marq::app::loadPipelineConfig(upside);
    EXPECT_EQ(flipped.source.turnDegrees, 0);
    EXPECT_EQ(flipped.source.v4l2.rotationDegrees, 180);
}

TEST(PipelineConfig, ErrorsNameTheFileLineAndWhatWasExpected) {
    struct Case {
        std::string text, message;
    };
    const Case cases[] = {
        {"source:\n  path: a.y4m\n  colour: red\n", ":3: unknown key 'colour' in source"},
        {"tracker:\n  marker_size: big\n", ":2: 'tracker.marker_size' must be a length in metres"},
        {"tracker:\n  marker_size: -0.1\n", ":2: tracker.marker_size must be positive"},
        {"source:\n  pacing: slow\n", ":2: source.pacing must be 'realtime' or 'fast'"},
        {"source:\n  type: usb\n",
         ":2: source.type 'usb' is not known (known: y4m, raw, v4l2, libcamera)"},
        {"source:\n  rotation: 180\n", ":2: source.rotation needs source.type: v4l2 or libcamera"},
        {"source:\n  type: v4l2\n  modes: [640x480, big]\n",
         ":3: source.modes: 'big' is not a size WxH"},
        {"source:\n  type: libcamera\n  modes: [640x480]\n",
         ":3: source.modes needs source.type: v4l2"},
        {"source:\n  type: v4l2\n  camera_id: vimc\n",
         ":3: source.camera_id needs source.type: libcamera"},
        {"source:\n  type: libcamera\n  rotation: 45\n",
         ":3: source.rotation must be 0, 90, 180 or 270"},
        {"source:\n  type: libcamera\n  device: /dev/video0\n",
         ":3: source.device needs source.type: v4l2"},
        {"source:\n  width: 320\n", ":2: source.width needs source.type: v4l2 or libcamera"},
        {"source:\n  device: /dev/video0\n", ":2: source.device needs source.type: v4l2"},
        {"source:\n  type: v4l2\n  loop: true\n", ":3: source.loop is for recorded video"},
        {"source:\n  type: v4l2\n  formats: [rgb]\n", ":3: unknown pixel format 'rgb'"},
        {"source:\n  type: v4l2\n  buffers: 1\n", ":3: source.buffers must be 2..32"},
        {"tracker:\n  families: [tag99]\n", ":2: unknown marker family 'tag99'"},
        {"log_level: loud\n", ":1: unknown log level 'loud'"},
        {"source: [1, 2\n", "YAML syntax error"},
        {"sauce: {}\n", ":1: unknown key 'sauce'"},
    };
    for (const Case& c : cases) {
        const auto file = writeConfig("bad.yaml", c.text);
        EXPECT_THAT([&] { marq::app::loadPipelineConfig(file); },
                    ThrowsMessage<marq::Error>(HasSubstr(c.message)))
            << c.text;
        EXPECT_THAT([&] { marq::app::loadPipelineConfig(file); },
                    ThrowsMessage<marq::Error>(HasSubstr(file.string())));
    }
}

TEST(PipelineConfig, MissingFileIsAClearError) {
    EXPECT_THAT([] { marq::app::loadPipelineConfig("/nonexistent/marqd.yaml"); },
                ThrowsMessage<marq::Error>(HasSubstr("/nonexistent/marqd.yaml: cannot open")));
}

}  // namespace

namespace {

TEST(PipelineConfig, StateSectionIsOffByDefault) {
    const auto config =
        marq::app::loadPipelineConfig(writeConfig("nostate.yaml", "max_frames: 3\n"));
    EXPECT_FALSE(config.state.enabled);
    EXPECT_TRUE(config.state.telemetry);
    EXPECT_EQ(config.stallAfterFrames, -1);
}

#if MARQ_WITH_DDS
TEST(PipelineConfig, ReadsTheStateAndDdsSections) {
    const auto file = writeConfig("state.yaml",
                                  "state:\n"
                                  "  enabled: true\n"
                                  "  device: kiosk1\n"
                                  "  group: hall\n"
                                  "  offline_directory: device-journal\n"
                                  "  telemetry: false\n"
                                  "dds:\n"
                                  "  domain: 17\n"
                                  "  peers: [10.0.0.1, 10.0.0.2]\n"
                                  "  interfaces: [eth0]\n"
                                  "debug:\n"
                                  "  stall_after_frames: 100\n");
    const auto config = marq::app::loadPipelineConfig(file);
    EXPECT_TRUE(config.state.enabled);
    EXPECT_EQ(config.state.device, "kiosk1");
    EXPECT_EQ(config.state.group, "hall");
    EXPECT_EQ(config.state.offlineDirectory, file.parent_path() / "device-journal");
    EXPECT_FALSE(config.state.telemetry);
    EXPECT_EQ(config.state.transport.domain, 17);
    EXPECT_EQ(config.state.transport.peers, (std::vector<std::string>{"10.0.0.1", "10.0.0.2"}));
    EXPECT_EQ(config.state.transport.interfaces, std::vector<std::string>{"eth0"});
    EXPECT_FALSE(config.state.transport.security.enabled);
    EXPECT_EQ(config.stallAfterFrames, 100);
}
#endif

TEST(PipelineConfig, BadStateKeysNameTheLine) {
    struct Case {
        std::string yaml, message;
    };
    const std::vector<Case> cases = {
        {"state:\n  enabled: true\n  server: x\n", ":3: unknown key 'server' in state"},
        {"state:\n  enabled: maybe\n", ":2: 'state.enabled' must be true or false"},
        {"state:\n  device: \"a/b\"\n", ":2: state.device must be a non-empty name"},
        {"debug:\n  stall_after_frames: 0\n", ":2: debug.stall_after_frames must be 1 or more"},
        {"debug:\n  stall: 3\n", ":2: unknown key 'stall' in debug"},
#if MARQ_WITH_DDS
        {"state:\n  enabled: true\ndds:\n  domain: 999\n", ":4:"},
#endif
    };
    for (std::size_t i = 0; i < cases.size(); ++i) {
        const auto file = writeConfig("badstate" + std::to_string(i) + ".yaml", cases[i].yaml);
        EXPECT_THAT([&] { marq::app::loadPipelineConfig(file); },
                    ThrowsMessage<marq::Error>(HasSubstr(cases[i].message)))
            << cases[i].yaml;
    }
}

}  // namespace
