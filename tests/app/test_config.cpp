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

TEST(PipelineConfig, EmptyFileGivesDefaults) {
    const auto config = marq::app::loadPipelineConfig(writeConfig("empty.yaml", ""));
    EXPECT_TRUE(config.compose);
    EXPECT_FALSE(config.calibration);
    EXPECT_EQ(config.tracker.backend, "apriltag");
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
        {"source:\n  type: v4l2\n", ":2: source.type 'v4l2' is not known"},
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
