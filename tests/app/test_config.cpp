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
    EXPECT_FALSE(config.compositor.enabled);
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
    const auto& v = config.source.camera;
    EXPECT_EQ(config.source.kind, marq::capture::SourceKind::V4l2);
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
    EXPECT_TRUE(config.compositor.enabled);
    EXPECT_FALSE(config.calibration);
    EXPECT_EQ(config.tracker.backend, "marq");
}

TEST(PipelineConfig, V4l2ModeOverrideReplacesTheDriversList) {
    const auto file = writeConfig("modes.yaml",
                                  "source:\n  type: v4l2\n  modes: [1280x720, 640x480]\n"
                                  "  hflip: true\n");
    const auto config = marq::app::loadPipelineConfig(file);
    ASSERT_EQ(config.source.camera.modes.size(), 2u);
    EXPECT_EQ(config.source.camera.modes[0], (marq::capture::FrameSize{1280, 720}));
    EXPECT_EQ(config.source.camera.modes[1], (marq::capture::FrameSize{640, 480}));
    EXPECT_TRUE(config.source.camera.horizontalFlip);
}

TEST(PipelineConfig, LibcameraSourceKeys) {
    const auto file = writeConfig("libcamera.yaml",
                                  "source:\n  type: libcamera\n  camera_id: vimc\n  width: 320\n"
                                  "  height: 240\n  formats: [nv12, grey]\n  buffers: 3\n"
                                  "  rotation: 180\n  hflip: true\n  exposure_us: 8000\n"
                                  "  analogue_gain: 2.5\n");
    const auto config = marq::app::loadPipelineConfig(file);
    const auto& lc = config.source.camera;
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
    EXPECT_EQ(config.source.camera.rotationDegrees, 0);
    EXPECT_TRUE(config.source.camera.horizontalFlip);
    const auto upside = writeConfig("upside.yaml", "source:\n  type: v4l2\n  rotation: 180\n");
    const auto flipped = marq::app::loadPipelineConfig(upside);
    EXPECT_EQ(flipped.source.turnDegrees, 0);
    EXPECT_EQ(flipped.source.camera.rotationDegrees, 180);
}

TEST(PipelineConfig, ErrorsNameTheFileLineAndWhatWasExpected) {
    struct Case {
        std::string text, message;
    };
    const Case cases[] = {
        {"source:\n  path: a.y4m\n  colour: red\n", ":3: unknown key 'colour' in source"},
        {"tracker:\n  marker_size: big\n", ":2: 'tracker.marker_size' must be a number (metres)"},
        {"tracker:\n  marker_size: -0.1\n", ":2: tracker.marker_size must be positive"},
        {"source:\n  pacing: slow\n",
         ":2: source.pacing 'slow' is not known (known: realtime, fast)"},
        {"source:\n  type: usb\n",
         ":2: source.type 'usb' is not known (known: y4m, raw, v4l2, libcamera, auto, demo)"},
        {"source:\n  rotation: 180\n",
         ":2: source.rotation needs source.type: v4l2, libcamera or auto"},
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
        {"source:\n  width: 320\n", ":2: source.width needs source.type: v4l2, libcamera or auto"},
        {"source:\n  device: /dev/video0\n", ":2: source.device needs source.type: v4l2"},
        {"source:\n  type: v4l2\n  loop: true\n",
         ":3: source.loop needs source.type: y4m, raw or demo"},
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

// A misspelt key names its line and the key it probably meant, at every
// level of nesting.
TEST(PipelineConfig, UnknownKeysSuggestTheClosestKnownOne) {
    struct Case {
        std::string text, message;
    };
    const Case cases[] = {
        {"max_frames: 3\nsauce:\n  type: y4m\n",
         ":2: unknown key 'sauce' in the configuration, did you mean 'source'?"},
        {"source:\n  type: y4m\n  pacnig: fast\n",
         ":3: unknown key 'pacnig' in source, did you mean 'pacing'?"},
        {"tracker:\n  marker_size: 0.05\n  full_frame_intervall: 4\n",
         ":3: unknown key 'full_frame_intervall' in tracker, did you mean 'full_frame_interval'?"},
        {"tracker:\n  pose_filter:\n    min_cutof: 1.0\n",
         ":3: unknown key 'min_cutof' in tracker.pose_filter, did you mean 'min_cutoff'?"},
        {"display:\n  profilling: true\n",
         ":2: unknown key 'profilling' in display, did you mean 'profiling'?"},
    };
    for (const Case& c : cases) {
        const auto file = writeConfig("typo.yaml", c.text);
        EXPECT_THAT([&] { marq::app::loadPipelineConfig(file); },
                    ThrowsMessage<marq::Error>(HasSubstr(file.string() + c.message)))
            << c.text;
    }
    // Nothing close: no guess, only the list.
    const auto far = writeConfig("far.yaml", "source:\n  colour: red\n");
    EXPECT_THAT([&] { marq::app::loadPipelineConfig(far); },
                ThrowsMessage<marq::Error>(::testing::AllOf(
                    HasSubstr(":2: unknown key 'colour' in source (known: type, path, pacing"),
                    ::testing::Not(HasSubstr("did you mean")))));
}

// Out of range: the message carries the range, the unit and the value given.
TEST(PipelineConfig, OutOfRangeValuesNameTheRangeAndUnit) {
    struct Case {
        std::string text, message;
    };
    const Case cases[] = {
        {"tracker:\n  full_frame_interval: 0\n",
         ":2: tracker.full_frame_interval must be 1..1000 (frames), got 0"},
        {"tracker:\n  template_min_confidence: 1.5\n",
         ":2: tracker.template_min_confidence must be in (0, 1] (correlation), got 1.5"},
        {"tracker:\n  roi_margin: 5000\n",
         ":2: tracker.roi_margin must be 0..4096 (pixels), got 5000"},
        {"tracker:\n  frame_rate: 0\n",
         ":2: tracker.frame_rate must be in (0, 10000] (frames per second), got 0"},
        {"tracker:\n  pose_filter:\n    beta: -1\n",
         ":3: tracker.pose_filter.beta must be 0 or more (per m/s), got -1"},
        {"tracker:\n  board_unit: 0\n",
         ":2: tracker.board_unit must be positive (metres per unit), got 0"},
        {"source:\n  type: v4l2\n  width: -640\n",
         ":3: source.width must be positive (pixels), got -640"},
        {"source:\n  type: v4l2\n  buffers: 33\n", ":3: source.buffers must be 2..32, got 33"},
        {"debug:\n  stall_after_frames: 0\n",
         ":2: debug.stall_after_frames must be 1 or more (frames), got 0"},
    };
    for (const Case& c : cases) {
        const auto file = writeConfig("range.yaml", c.text);
        EXPECT_THAT([&] { marq::app::loadPipelineConfig(file); },
                    ThrowsMessage<marq::Error>(HasSubstr(file.string() + c.message)))
            << c.text;
    }
}

// Every enumerated key refuses a wrong name with the allowed ones (and a
// guess when the name is close to one of them).
TEST(PipelineConfig, BadEnumNamesListTheAllowedOnes) {
    struct Case {
        std::string text, message;
    };
    const Case cases[] = {
        {"source:\n  type: usb\n",
         ":2: source.type 'usb' is not known (known: y4m, raw, v4l2, libcamera, auto, demo)"},
        {"source:\n  type: v4l\n",
         ":2: source.type 'v4l' is not known, did you mean 'v4l2'? (known: y4m, raw, v4l2, "
         "libcamera, auto, demo)"},
        {"source:\n  pacing: slow\n",
         ":2: source.pacing 'slow' is not known (known: realtime, fast)"},
        {"tracker:\n  backend: opencv\n",
         ":2: tracker.backend 'opencv' is not known (known: marq, apriltag)"},
        {"tracker:\n  undistortion: table\n",
         ":2: tracker.undistortion 'table' is not known (known: lut, iterative)"},
        {"compositor:\n  planes: two\n",
         ":2: compositor.planes 'two' is not known (known: auto, one)"},
    };
    for (const Case& c : cases) {
        const auto file = writeConfig("enum.yaml", c.text);
        EXPECT_THAT([&] { marq::app::loadPipelineConfig(file); },
                    ThrowsMessage<marq::Error>(HasSubstr(file.string() + c.message)))
            << c.text;
    }
}

// One camera configuration serves both backends: the shared keys land in
// the same place whichever backend reads them.
TEST(PipelineConfig, OneCameraConfigurationForBothBackends) {
    const std::string keys =
        "  width: 320\n  height: 240\n  formats: [nv12]\n  buffers: 3\n"
        "  rotation: 180\n  vflip: true\n";
    const auto v4l2 =
        marq::app::loadPipelineConfig(writeConfig("v4l2.yaml", "source:\n  type: v4l2\n" + keys));
    const auto libcamera = marq::app::loadPipelineConfig(
        writeConfig("libcamera.yaml", "source:\n  type: libcamera\n" + keys));
    for (const auto* c : {&v4l2.source.camera, &libcamera.source.camera}) {
        EXPECT_EQ(c->width, 320);
        EXPECT_EQ(c->height, 240);
        EXPECT_EQ(c->formats,
                  std::vector<marq::capture::PixelFormat>{marq::capture::PixelFormat::Nv12});
        EXPECT_EQ(c->buffers, 3);
        EXPECT_EQ(c->rotationDegrees, 180);
        EXPECT_TRUE(c->verticalFlip);
    }
    EXPECT_EQ(libcamera.source.kind, marq::capture::SourceKind::Libcamera);
}

// The reference tables are generated from the same tables that read the
// file: every key appears, with its range and unit.
TEST(PipelineConfig, ReferenceListsEveryKeyWithRangeAndUnit) {
    const std::string reference = marq::app::pipelineConfigReference();
    EXPECT_THAT(reference, HasSubstr("### `source`"));
    EXPECT_THAT(reference, HasSubstr("### `tracker.pose_filter`"));
    EXPECT_THAT(reference, HasSubstr("| `full_frame_interval` | integer 1..1000, frames | `1` |"));
    EXPECT_THAT(reference,
                HasSubstr("| `type` | one of y4m, raw, v4l2, libcamera, auto, demo | `y4m` |"));
    EXPECT_THAT(reference, HasSubstr("Needs source.type: v4l2."));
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
