#include "marq/app/config.h"

#include <yaml-cpp/yaml.h>

#include <string>

#include "marq/base/config_table.h"
#include "marq/base/error.h"
#include "marq/base/yaml_reader.h"

namespace marq::app {
namespace {

using config::Field;
using config::Range;
using config::Self;
using Keys = config::Keys<PipelineConfig>;

const config::Section<PipelineConfig>& cameraSection() {
    static const config::Section<PipelineConfig> section(
        "camera", "The camera's intrinsics.",
        {Keys::path("calibration", &PipelineConfig::calibration,
                    "OpenCV FileStorage or ROS camera_info YAML (below, \"Calibration files\").")});
    return section;
}

const config::Section<PipelineConfig>& debugSection() {
    static const config::Section<PipelineConfig> section(
        "debug", "Test aids (below, \"Test aids\"); never set on a device.",
        {Keys::integer("stall_after_frames", &PipelineConfig::stallAfterFrames, Range::atLeast(1),
                       "frames",
                       "marqd only: stop making progress after N frames (-1, the default: "
                       "never)."),
         Keys::integer("frame_delay_ms", &PipelineConfig::frameDelayMs, Range::between(0, 10000),
                       "ms",
                       "marqd only: sleep this long after each frame, a consumer slower than the "
                       "camera (0, the default: never).")});
    return section;
}

void readLogLevel(const Field& f, PipelineConfig& c) {
    c.logLevel = parseLogLevel(f.reader.scalar<std::string>(f.node, f.name, "a level name"));
}

// The `dds:` section is the net room's (it names the file and line too):
// marq-stated and `marq state` read the same one. Here it is only allowed.
void leaveToNet(const Field&, PipelineConfig&) {}

const config::Section<PipelineConfig>& rootSection() {
    static const config::Section<PipelineConfig> section(
        "", "The run: its sections and where its results go.",
        {Keys::section("source", &PipelineConfig::source, capture::sourceSection()),
         Keys::section("camera", Self{}, cameraSection()),
         Keys::section("tracker", &PipelineConfig::tracker, track::trackerSection()),
         Keys::section("compositor", &PipelineConfig::compositor, gfx::compositorSection()),
         Keys::path("output", &PipelineConfig::output, ".y4m video or a PNG directory."),
         Keys::path("scene", &PipelineConfig::scene,
                    "XML scene file drawn on the markers (docs/scene.md); none: a cube on "
                    "every marker."),
         Keys::path("ui", &PipelineConfig::ui,
                    "2D widget layer: UI file with a layout per screen size (docs/widgets.md)."),
         Keys::section("input", &PipelineConfig::input, hal::inputSection()),
         Keys::section("display", &PipelineConfig::display, gfx::displaySection()),
         Keys::path("stats", &PipelineConfig::statsFile, "JSON written at the end of the run."),
         Keys::path("detections", &PipelineConfig::detectionsFile, "JSON lines, one per frame."),
         Keys::integer("max_frames", &PipelineConfig::maxFrames, Range::any(), "frames",
                       "Stop after N frames; -1: no limit."),
         Keys::custom("log_level", "one of", "error, warning, notice, info, debug", "",
                      "MARQ_LOG_LEVEL wins.", readLogLevel),
         Keys::section("state", &PipelineConfig::state, net::stateSection()),
         Keys::custom("dds", "mapping", "", "",
                      "The transport, read by the net room (below, \"Shared state\").", leaveToNet),
         Keys::section("debug", Self{}, debugSection())});
    return section;
}

}  // namespace

PipelineConfig loadPipelineConfig(const std::filesystem::path& file) {
    const YamlReader reader(file);
    const YAML::Node root = reader.load();
    PipelineConfig config;
    if (root.IsNull()) return config;
    rootSection().read(reader, root, config);
#if MARQ_WITH_DDS
    // Parsed (and checked) by the net room, which names the file and line.
    if (root["dds"] || config.state.enabled)
        config.state.transport = net::loadTransportConfig(file);
#else
    if (config.state.enabled)
        reader.fail(root["state"]["enabled"],
                    "state.enabled: this build has no DDS (configure with MARQ_WITH_DDS=ON and "
                    "cyclonedds-dev)");
#endif
    return config;
}

std::string pipelineConfigReference() { return rootSection().markdown(); }

}  // namespace marq::app
