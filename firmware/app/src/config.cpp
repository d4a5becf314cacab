#include "marq/app/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <set>

#include "marq/base/error.h"
#include "marq/base/yaml_reader.h"

namespace marq::app {
namespace {

using Reader = YamlReader;

}  // namespace

PipelineConfig loadPipelineConfig(const std::filesystem::path& file) {
    const Reader r(file);
    const YAML::Node root = r.load();
    PipelineConfig config;
    if (root.IsNull()) return config;
    r.onlyKeys(
        root, "the configuration",
        {"source", "camera", "tracker", "compositor", "output", "stats", "detections", "max_frames",
         "log_level", "state", "dds", "debug", "scene", "ui", "display", "input"});

    if (const YAML::Node source = root["source"]) {
        r.onlyKeys(source, "source", {"type",         "path",
                                      "pacing",       "loop",
                                      "device",       "width",
                                      "height",       "formats",
                                      "buffers",      "fps",
                                      "dmabuf",       "exposure",
                                      "gain",         "lock_auto_exposure",
                                      "camera_id",    "rotation",
                                      "hflip",        "vflip",
                                      "modes",        "exposure_us",
                                      "analogue_gain"});
        if (source["type"]) {
            config.source.type = r.scalar<std::string>(source["type"], "source.type", "a string");
            if (config.source.type != "y4m" && config.source.type != "raw" &&
                config.source.type != "v4l2" && config.source.type != "libcamera")
                r.fail(source["type"], "source.type '" + config.source.type +
                                           "' is not known (known: y4m, raw, v4l2, libcamera)");
        }
        const bool camera = config.source.live();
        const bool isV4l2 = config.source.type == "v4l2";
        const bool isLibcamera = config.source.type == "libcamera";
        for (const char* key :
             {"width", "height", "formats", "buffers", "rotation", "hflip", "vflip"}) {
            if (source[key] && !camera)
                r.fail(source[key],
                       std::string("source.") + key + " needs source.type: v4l2 or libcamera");
        }
        for (const char* key :
             {"device", "fps", "dmabuf", "exposure", "gain", "lock_auto_exposure", "modes"}) {
            if (source[key] && !isV4l2)
                r.fail(source[key], std::string("source.") + key + " needs source.type: v4l2");
        }
        for (const char* key : {"camera_id", "exposure_us", "analogue_gain"}) {
            if (source[key] && !isLibcamera)
                r.fail(source[key], std::string("source.") + key + " needs source.type: libcamera");
        }
        for (const char* key : {"path", "pacing", "loop"}) {
            if (source[key] && camera)
                r.fail(source[key],
                       std::string("source.") + key + " is for recorded video, not a camera");
        }
        auto& v = config.source.v4l2;
        if (source["device"])
            v.device = r.scalar<std::string>(source["device"], "source.device", "a device path");
        if (source["width"])
            v.width = r.scalar<int>(source["width"], "source.width", "a width in pixels");
        if (source["height"])
            v.height = r.scalar<int>(source["height"], "source.height", "a height in pixels");
        if (source["buffers"])
            v.buffers = r.scalar<int>(source["buffers"], "source.buffers", "an integer 2..32");
        if (source["fps"]) v.fps = r.scalar<int>(source["fps"], "source.fps", "frames per second");
        if (source["dmabuf"])
            v.exportDmabuf = r.scalar<bool>(source["dmabuf"], "source.dmabuf", "true or false");
        if (source["exposure"])
            v.exposure =
                r.scalar<int>(source["exposure"], "source.exposure", "an integer (100 us units)");
        if (source["gain"]) v.gain = r.scalar<int>(source["gain"], "source.gain", "an integer");
        if (source["lock_auto_exposure"])
            v.lockAutoExposure = r.scalar<bool>(source["lock_auto_exposure"],
                                                "source.lock_auto_exposure", "true or false");
        if (const YAML::Node formats = source["formats"]) {
            if (!formats.IsSequence())
                r.fail(formats, "source.formats must be a list, e.g. [grey, nv12]");
            v.formats.clear();
            for (const auto& f : formats) {
                try {
                    v.formats.push_back(capture::parsePixelFormat(
                        r.scalar<std::string>(f, "source.formats", "a format name")));
                } catch (const Error& e) {
                    r.fail(f, e.what());
                }
            }
        }
        if (const YAML::Node modes = source["modes"]) {
            if (!modes.IsSequence())
                r.fail(modes, "source.modes must be a list of sizes, e.g. [1280x720, 640x480]");
            for (const auto& m : modes) {
                const auto text = r.scalar<std::string>(m, "source.modes", "a size WxH");
                int w = 0, h = 0;
                char x = 0, rest = 0;
                if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' ||
                    w <= 0 || h <= 0)
                    r.fail(m, "source.modes: '" + text + "' is not a size WxH, e.g. 640x480");
                v.modes.push_back({w, h});
            }
        }
        auto& lc = config.source.libcamera;
        lc.width = v.width;
        lc.height = v.height;
        lc.buffers = v.buffers;
        if (source["formats"]) lc.formats = v.formats;
        if (source["camera_id"])
            lc.camera = r.scalar<std::string>(source["camera_id"], "source.camera_id",
                                              "a libcamera camera id, part of one, or an index");
        if (source["rotation"]) {
            const int degrees =
                r.scalar<int>(source["rotation"], "source.rotation", "0, 90, 180 or 270");
            if (degrees != 0 && degrees != 90 && degrees != 180 && degrees != 270)
                r.fail(source["rotation"],
                       "source.rotation must be 0, 90, 180 or 270 (degrees clockwise)");
            // The camera turns by 180 (its flips); a quarter turn is a pass
            // over each frame (capture::RotatingSource) after the flips.
            if (degrees == 90 || degrees == 270) {
                config.source.turnDegrees = degrees;
            } else {
                v.rotationDegrees = degrees;
            }
        }
        if (source["hflip"])
            v.horizontalFlip = r.scalar<bool>(source["hflip"], "source.hflip", "true or false");
        if (source["vflip"])
            v.verticalFlip = r.scalar<bool>(source["vflip"], "source.vflip", "true or false");
        lc.rotationDegrees = v.rotationDegrees;
        lc.horizontalFlip = v.horizontalFlip;
        lc.verticalFlip = v.verticalFlip;
        if (source["exposure_us"])
            lc.exposureUs = r.scalar<int>(source["exposure_us"], "source.exposure_us",
                                          "an exposure time in microseconds");
        if (source["analogue_gain"])
            lc.analogueGain = r.scalar<float>(source["analogue_gain"], "source.analogue_gain",
                                              "a gain factor, e.g. 2.0");
        if (camera && (v.width <= 0 || v.height <= 0))
            r.fail(source, "source.width and source.height must be positive");
        if (camera && (v.buffers < 2 || v.buffers > 32))
            r.fail(source["buffers"], "source.buffers must be 2..32");
        if (camera && v.fps && *v.fps <= 0) r.fail(source["fps"], "source.fps must be positive");
        if (source["path"]) config.source.path = r.path(source["path"], "source.path");
        if (source["pacing"]) {
            const auto pacing =
                r.scalar<std::string>(source["pacing"], "source.pacing", "a string");
            if (pacing == "realtime")
                config.source.pacing = capture::Pacing::RealTime;
            else if (pacing == "fast")
                config.source.pacing = capture::Pacing::AsFastAsPossible;
            else
                r.fail(source["pacing"],
                       "source.pacing must be 'realtime' or 'fast', got '" + pacing + "'");
        }
        if (source["loop"])
            config.source.loop = r.scalar<bool>(source["loop"], "source.loop", "true or false");
    }
    if (const YAML::Node camera = root["camera"]) {
        r.onlyKeys(camera, "camera", {"calibration"});
        if (camera["calibration"])
            config.calibration = r.path(camera["calibration"], "camera.calibration");
    }
    if (const YAML::Node tracker = root["tracker"]) {
        r.onlyKeys(tracker, "tracker",
                   {"backend", "families", "marker_size", "max_bit_errors", "decimate", "threads",
                    "boards", "board_unit", "pose_filter", "frame_rate", "undistortion",
                    "undistortion_cache", "templates", "template_min_confidence",
                    "full_frame_interval", "roi_margin"});
        auto& t = config.tracker;
        if (tracker["backend"])
            t.backend = r.scalar<std::string>(tracker["backend"], "tracker.backend", "a string");
        if (const YAML::Node families = tracker["families"]) {
            if (!families.IsSequence())
                r.fail(families, "tracker.families must be a list, e.g. [tag36h11]");
            t.families.clear();
            for (const auto& f : families) {
                try {
                    t.families.push_back(track::parseFamily(
                        r.scalar<std::string>(f, "tracker.families", "a family name")));
                } catch (const Error& e) {
                    r.fail(f, e.what());
                }
            }
        }
        if (tracker["marker_size"]) {
            const double size = r.scalar<double>(tracker["marker_size"], "tracker.marker_size",
                                                 "a length in metres");
            if (!(size > 0))
                r.fail(tracker["marker_size"], "tracker.marker_size must be positive (metres)");
            t.markerSizeM = size;
        }
        if (tracker["max_bit_errors"])
            t.maxBitErrors = r.scalar<int>(tracker["max_bit_errors"], "tracker.max_bit_errors",
                                           "an integer 0..3");
        if (tracker["decimate"])
            t.decimate = r.scalar<float>(tracker["decimate"], "tracker.decimate", "a number 1..8");
        if (tracker["threads"])
            t.threads = r.scalar<int>(tracker["threads"], "tracker.threads", "an integer");
        double boardUnit = 0.001;  // ARToolKit's board files are in millimetres
        if (tracker["board_unit"]) {
            boardUnit = r.scalar<double>(tracker["board_unit"], "tracker.board_unit",
                                         "metres per board-file unit");
            if (!(boardUnit > 0))
                r.fail(tracker["board_unit"], "tracker.board_unit must be positive");
        }
        if (const YAML::Node boards = tracker["boards"]) {
            if (!boards.IsSequence())
                r.fail(boards,
                       "tracker.boards must be a list of board files (.yaml, or ARToolKit .cfg)");
            for (const auto& b : boards)
                t.boards.push_back(track::loadMarkerBoard(r.path(b, "tracker.boards"), boardUnit));
        }
        if (const YAML::Node filter = tracker["pose_filter"]) {
            r.onlyKeys(filter, "tracker.pose_filter",
                       {"enabled", "min_cutoff", "beta", "d_cutoff"});
            auto& f = t.poseFilter;
            f.enabled =
                !filter["enabled"] ||
                r.scalar<bool>(filter["enabled"], "tracker.pose_filter.enabled", "true or false");
            auto positive = [&](const char* key, double& value) {
                if (!filter[key]) return;
                const std::string name = std::string("tracker.pose_filter.") + key;
                value = r.scalar<double>(filter[key], name, "a positive number");
                if (!(value > 0)) r.fail(filter[key], name + " must be positive");
            };
            positive("min_cutoff", f.minCutoffHz);
            positive("d_cutoff", f.derivativeCutoffHz);
            if (filter["beta"]) {
                f.beta =
                    r.scalar<double>(filter["beta"], "tracker.pose_filter.beta", "a number >= 0");
                if (!(f.beta >= 0))
                    r.fail(filter["beta"], "tracker.pose_filter.beta must not be negative");
            }
        }
        if (tracker["undistortion"]) {
            const auto mode = r.scalar<std::string>(tracker["undistortion"], "tracker.undistortion",
                                                    "lut or iterative");
            if (mode != "lut" && mode != "iterative")
                r.fail(tracker["undistortion"], "tracker.undistortion must be lut or iterative");
            t.undistortionLut = mode == "lut";
        }
        if (tracker["undistortion_cache"])
            t.undistortionCacheDirectory =
                r.path(tracker["undistortion_cache"], "tracker.undistortion_cache").string();
        if (tracker["frame_rate"]) {
            t.frameRateHz =
                r.scalar<double>(tracker["frame_rate"], "tracker.frame_rate", "frames per second");
            if (!(t.frameRateHz > 0 && t.frameRateHz <= 10000))
                r.fail(tracker["frame_rate"], "tracker.frame_rate must be 0..10000");
        }
        if (const YAML::Node templates = tracker["templates"]) {
            if (!templates.IsSequence())
                r.fail(templates, "tracker.templates must be a list of pattern files (.patt)");
            for (const auto& pattern : templates)
                t.templateFiles.push_back(r.path(pattern, "tracker.templates"));
            if (!t.templateFiles.empty() &&
                std::find(t.families.begin(), t.families.end(), track::MarkerFamily::Template) ==
                    t.families.end())
                t.families.push_back(track::MarkerFamily::Template);
        }
        if (tracker["template_min_confidence"]) {
            t.templateMinConfidence =
                r.scalar<double>(tracker["template_min_confidence"],
                                 "tracker.template_min_confidence", "a correlation 0..1");
            if (!(t.templateMinConfidence > 0 && t.templateMinConfidence <= 1))
                r.fail(tracker["template_min_confidence"],
                       "tracker.template_min_confidence must be in (0, 1]");
        }
        if (tracker["full_frame_interval"]) {
            t.fullFrameInterval = r.scalar<int>(tracker["full_frame_interval"],
                                                "tracker.full_frame_interval", "frames 1..1000");
            if (t.fullFrameInterval < 1 || t.fullFrameInterval > 1000)
                r.fail(tracker["full_frame_interval"],
                       "tracker.full_frame_interval must be 1..1000 frames");
        }
        if (tracker["roi_margin"]) {
            t.roiMarginPx =
                r.scalar<int>(tracker["roi_margin"], "tracker.roi_margin", "pixels 0..4096");
            if (t.roiMarginPx < 0 || t.roiMarginPx > 4096)
                r.fail(tracker["roi_margin"], "tracker.roi_margin must be 0..4096 pixels");
        }
    }
    if (const YAML::Node compositor = root["compositor"]) {
        r.onlyKeys(compositor, "compositor", {"backend", "enabled", "device", "planes"});
        if (compositor["device"])
            config.compositorDevice =
                r.scalar<std::string>(compositor["device"], "compositor.device", "a string");
        if (compositor["planes"]) {
            config.compositorPlanes =
                r.scalar<std::string>(compositor["planes"], "compositor.planes", "auto or one");
            if (config.compositorPlanes != "auto" && config.compositorPlanes != "one")
                r.fail(compositor["planes"], "compositor.planes must be auto or one");
        }
        if (compositor["backend"])
            config.compositorBackend =
                r.scalar<std::string>(compositor["backend"], "compositor.backend", "a string");
        if (compositor["enabled"])
            config.compose =
                r.scalar<bool>(compositor["enabled"], "compositor.enabled", "true or false");
    }
    if (root["output"]) config.output = r.path(root["output"], "output");
    if (root["scene"]) config.scene = r.path(root["scene"], "scene");
    if (root["ui"]) config.ui = r.path(root["ui"], "ui");
    if (const YAML::Node display = root["display"]) {
        r.onlyKeys(display, "display", {"profiling", "font"});
        if (display["profiling"])
            config.profiling =
                r.scalar<bool>(display["profiling"], "display.profiling", "true or false");
        if (display["font"]) config.font = r.path(display["font"], "display.font");
    }
    if (const YAML::Node input = root["input"]) {
        r.onlyKeys(input, "input", {"board", "devices"});
        if (input["board"]) config.input.board = r.path(input["board"], "input.board");
        if (input["devices"]) config.input.devices = r.strings(input["devices"], "input.devices");
        if (!config.input.board) r.fail(input, "input needs 'board' (the key map)");
    }
    if (root["stats"]) config.statsFile = r.path(root["stats"], "stats");
    if (root["detections"]) config.detectionsFile = r.path(root["detections"], "detections");
    if (root["max_frames"])
        config.maxFrames = r.scalar<long>(root["max_frames"], "max_frames", "an integer");
    if (root["log_level"]) {
        try {
            config.logLevel = parseLogLevel(
                r.scalar<std::string>(root["log_level"], "log_level", "a level name"));
        } catch (const Error& e) {
            r.fail(root["log_level"], e.what());
        }
    }
    if (const YAML::Node state = root["state"]) {
        r.onlyKeys(state, "state",
                   {"enabled", "device", "group", "offline_directory", "telemetry"});
        auto& s = config.state;
        if (state["enabled"])
            s.enabled = r.scalar<bool>(state["enabled"], "state.enabled", "true or false");
        if (state["device"]) {
            s.device = r.scalar<std::string>(state["device"], "state.device", "a device name");
            if (s.device.empty() || s.device.find_first_of("/\n'\"") != std::string::npos)
                r.fail(state["device"],
                       "state.device must be a non-empty name without / or quotes");
        }
        if (state["group"])
            s.group =
                r.scalar<std::string>(state["group"], "state.group", "an interest group name");
        if (state["offline_directory"])
            s.offlineDirectory = r.path(state["offline_directory"], "state.offline_directory");
        if (state["telemetry"])
            s.telemetry = r.scalar<bool>(state["telemetry"], "state.telemetry", "true or false");
    }
#if MARQ_WITH_DDS
    // Parsed (and checked) by the net room, which names the file and line.
    if (root["dds"] || config.state.enabled)
        config.state.transport = net::loadTransportConfig(file);
#else
    if (config.state.enabled)
        r.fail(root["state"]["enabled"],
               "state.enabled: this build has no DDS (configure with MARQ_WITH_DDS=ON and "
               "cyclonedds-dev)");
#endif
    if (const YAML::Node debug = root["debug"]) {
        r.onlyKeys(debug, "debug", {"stall_after_frames"});
        if (debug["stall_after_frames"]) {
            config.stallAfterFrames = r.scalar<long>(debug["stall_after_frames"],
                                                     "debug.stall_after_frames", "an integer");
            if (config.stallAfterFrames < 1)
                r.fail(debug["stall_after_frames"], "debug.stall_after_frames must be 1 or more");
        }
    }
    return config;
}

}  // namespace marq::app
