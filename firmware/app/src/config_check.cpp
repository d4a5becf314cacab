#include "marq/app/config_check.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <functional>
#include <initializer_list>

#include "marq/base/calibration.h"
#include "marq/base/error.h"
#include "marq/base/yaml_reader.h"
#include "marq/capture/source_factory.h"
#include "marq/gfx/compositor.h"
#include "marq/gfx/scene_file.h"
#include "marq/gfx/ui.h"
#include "marq/hal/board.h"

namespace marq::app {
namespace {

// "FILE:LINE: KEY" of a key the configuration gave, for errors found in
// what it refers to (the loaders name their own file and line after it).
class KeyLines {
public:
    explicit KeyLines(const std::filesystem::path& file)
        : file_(file), root_(YamlReader(file).load()) {}

    std::string where(std::initializer_list<const char*> path) const {
        // The key's own line (a section's value starts a line below it).
        // yaml-cpp's Node assignment writes through to the node it refers
        // to: walk with reset().
        YAML::Node node;
        node.reset(root_);
        std::string key;
        int line = 0;
        for (const char* part : path) {
            key += (key.empty() ? "" : ".") + std::string(part);
            YAML::Node next;
            if (node.IsMap()) {
                for (const auto& entry : node) {
                    if (entry.first.Scalar() != part) continue;
                    line = entry.first.Mark().line + 1;
                    next.reset(entry.second);
                }
            }
            node.reset(next);
        }
        return file_.string() + (line > 0 ? ":" + std::to_string(line) : "") + ": " + key;
    }

private:
    std::filesystem::path file_;
    YAML::Node root_;
};

class Checker {
public:
    Checker(const std::filesystem::path& file, ConfigCheck& out) : lines_(file), out_(out) {}

    // Runs `load`; a marq::Error it throws becomes one error at `key`.
    void check(std::initializer_list<const char*> key, const std::function<void()>& load) {
        try {
            load();
        } catch (const std::exception& e) {
            out_.errors.push_back(lines_.where(key) + ": " + e.what());
        }
    }
    void fail(std::initializer_list<const char*> key, const std::string& message) {
        out_.errors.push_back(lines_.where(key) + ": " + message);
    }

private:
    KeyLines lines_;
    ConfigCheck& out_;
};

bool built(const std::vector<std::string>& names, const std::string& name) {
    return std::find(names.begin(), names.end(), name) != names.end();
}

void checkSource(const capture::SourceConfig& source, Checker& checker) {
    const auto kinds = capture::availableSourceKinds();
    if (source.kind == capture::SourceKind::Libcamera &&
        std::find(kinds.begin(), kinds.end(), source.kind) == kinds.end())
        checker.fail({"source", "type"},
                     "this build has no libcamera backend (configure with "
                     "MARQ_WITH_LIBCAMERA=ON and libcamera-dev)");
    const bool file =
        source.kind == capture::SourceKind::Y4m || source.kind == capture::SourceKind::Raw;
    if (!file) return;
    if (source.path.empty()) {
        checker.fail({"source"}, "a recording needs source.path");
    } else if (std::error_code statError;
               !std::filesystem::is_regular_file(source.path, statError)) {
        checker.fail({"source", "path"},
                     "no such file " + source.path.string() +
                         (statError ? " (" + statError.message() + ")" : std::string()));
    }
}

// The size the pipeline will run at as far as the file tells: the camera's
// wanted mode, else the calibration's, else marq's default 640x480.
std::pair<int, int> expectedSize(const PipelineConfig& config,
                                 const std::optional<CameraModel>& camera) {
    if (config.source.live()) return {config.source.camera.width, config.source.camera.height};
    if (camera) return {camera->width, camera->height};
    return {640, 480};
}

void checkReferences(const PipelineConfig& config, Checker& checker) {
    std::optional<CameraModel> camera;
    if (config.calibration)
        checker.check({"camera", "calibration"},
                      [&] { camera = loadCalibration(*config.calibration); });
    checker.check({"tracker"}, [&] {
        track::TrackerConfig tracker = config.tracker;
        tracker.camera = camera;
        track::createTracker(tracker);
    });
    if (!config.compositor.enabled) {
        if (config.output)
            checker.fail({"output"},
                         "an output was requested but compositing is disabled "
                         "(compositor.enabled: false)");
        return;
    }
    const auto backends = gfx::compositorBackends();
    if (!built(backends, config.compositor.backend)) {
        std::string list;
        for (const auto& b : backends) list += (list.empty() ? "" : ", ") + b;
        checker.fail(
            {"compositor", "backend"},
            "'" + config.compositor.backend + "' is not in this build (it has: " + list + ")");
    }
    // Not a structured binding: the lambdas below capture them.
    const std::pair<int, int> size = expectedSize(config, camera);
    const int width = size.first;
    const int height = size.second;
    if (config.scene)
        checker.check({"scene"}, [&] {
            gfx::scene::loadSceneFile(*config.scene, {camera, width, height});
        });
    if (config.ui) {
        checker.check({"ui"}, [&] {
            gfx::ui::ScreenOptions options;
            options.width = width;
            options.height = height;
            if (config.display.font) options.font = *config.display.font;
            gfx::ui::Screen::load(*config.ui, options);
        });
    }
    if (config.input.board) {
        if (!config.ui)
            checker.fail({"input", "board"},
                         "keys and touch drive the widget layer, which needs 'ui: FILE'");
        checker.check({"input", "board"}, [&] { hal::loadBoardFile(*config.input.board); });
    }
}

std::string summaryOf(const PipelineConfig& config) {
    std::string s = "source " + std::string(capture::sourceKindName(config.source.kind)) +
                    ", tracker " + config.tracker.backend + ", compositor " +
                    (config.compositor.enabled ? config.compositor.backend : "off");
    if (config.state.enabled) s += ", shared state on";
    return s;
}

}  // namespace

ConfigCheck checkPipelineConfig(const std::filesystem::path& file) {
    ConfigCheck result;
    PipelineConfig config;
    try {
        config = loadPipelineConfig(file);
    } catch (const Error& e) {
        result.errors.emplace_back(e.what());
        return result;
    }
    Checker checker(file, result);
    checkSource(config.source, checker);
    checkReferences(config, checker);
    result.summary = summaryOf(config);
    return result;
}

}  // namespace marq::app
