#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "commands.h"
#include "marq/app/frame_loop.h"
#include "marq/app/json_output.h"
#include "marq/app/pipeline.h"
#include "marq/base/calibration.h"
#include "marq/base/clock.h"
#include "marq/base/command_line.h"
#include "marq/base/error.h"
#include "marq/capture/raw_recording.h"
#include "marq/capture/still_image.h"
#include "marq/capture/y4m_source.h"
#include "marq/gfx/frame_sink.h"
#include "marq/gfx/framebuffer.h"
#include "marq/gfx/marker_content.h"
#include "marq/track/tracker.h"

namespace marq::app {
namespace {

class TrackCommand {
public:
    TrackCommand(track::TrackerConfig config, std::optional<CameraModel> calibration, bool json,
                 std::optional<std::filesystem::path> annotateTo)
        : config_(std::move(config)),
          calibration_(calibration),
          json_(json),
          annotateTo_(std::move(annotateTo)) {}

    void run(const std::string& input) {
        const std::filesystem::path path(input);
        if (path.extension() == ".y4m" || path.extension() == ".raw") {
            std::unique_ptr<capture::FrameSource> source;
            if (path.extension() == ".raw") {
                source = std::make_unique<capture::RawSource>(path);
            } else {
                source = std::make_unique<capture::Y4mSource>(path);
            }
            capture::FrameRef frame;
            while (nextFrame(*source, frame)) report(input, *frame);
        } else if (capture::StillImage::formatOf(path)) {
            const capture::StillImage image = capture::StillImage::load(path);
            const std::span<const track::Detection> found = report(input, image.frame());
            if (annotateTo_) writeAnnotated(*annotateTo_, image.frame(), found);
        } else {
            throw Error(input +
                        ": unsupported input (expected a .pgm, .png or .jpg image, a .y4m video "
                        "or a .raw recording)");
        }
    }

private:
    /// The frame as grey RGB with the tracker's overlay (outline, corner
    /// dots with corner 0 in its own colour, id label) as one PNG.
    static void writeAnnotated(const std::filesystem::path& out, const capture::Frame& frame,
                               std::span<const track::Detection> found) {
        gfx::MemoryFramebuffer picture(frame.width, frame.height);
        const gfx::FramebufferView view = picture.view();
        const capture::Plane& luma = frame.luma();
        for (int y = 0; y < frame.height; ++y) {
            const std::uint8_t* row = luma.data + static_cast<std::ptrdiff_t>(y) * luma.stride;
            for (int x = 0; x < frame.width; ++x) view.at(x, y) = gfx::rgb(row[x], row[x], row[x]);
        }
        gfx::FramebufferCanvas canvas(view);
        gfx::drawMarkerOverlay(canvas, found);
        gfx::writePng(out, view);
    }

    track::Tracker& trackerFor(int width, int height) {
        if (!tracker_ || width != width_ || height != height_) {
            track::TrackerConfig config = config_;
            if (calibration_) config.camera = cameraForVideo(*calibration_, width, height);
            tracker_ = track::createTracker(config);
            width_ = width;
            height_ = height;
        }
        return *tracker_;
    }

    /// Detects and prints; returns the detections (valid until the next call).
    std::span<const track::Detection> report(const std::string& input,
                                             const capture::Frame& frame) {
        track::Tracker& tracker = trackerFor(frame.width, frame.height);
        const std::int64_t start = monotonicNs();
        // Packed RGB recordings pay their table pass inside the timing, as live.
        const auto found = tracker.detect(luma_.view(frame));
        const double ms = static_cast<double>(monotonicNs() - start) * 1e-6;
        if (json_) {
            std::string line = detectionsJsonLine(input, static_cast<long>(frame.sequence),
                                                  frame.width, frame.height, ms, found);
            if (!config_.boards.empty()) line = withBoards(line, tracker.boardPoses());
            std::puts(line.c_str());
            return found;
        }
        std::printf("%s frame %llu: %zu markers (%.2f ms)\n", input.c_str(),
                    static_cast<unsigned long long>(frame.sequence), found.size(), ms);
        for (const track::Detection& d : found) {
            std::printf("  %s id %d corners", std::string(track::familyName(d.family)).c_str(),
                        d.id);
            for (const Vec2& c : d.corners) std::printf(" (%.2f, %.2f)", c.x(), c.y());
            if (d.hasPose)
                std::printf(" t (%.4f, %.4f, %.4f) m, err %.3f px", d.markerToCamera.t.x(),
                            d.markerToCamera.t.y(), d.markerToCamera.t.z(), d.reprojectionErrorPx);
            std::printf("\n");
        }
        for (const track::BoardPose& b : tracker.boardPoses()) {
            const std::string& name = config_.boards[static_cast<std::size_t>(b.board)].name;
            if (!b.valid) {
                std::printf("  board %s not seen\n", name.c_str());
                continue;
            }
            std::printf("  board %s: %d markers, t (%.4f, %.4f, %.4f) m, err %.3f px\n",
                        name.c_str(), b.markersUsed, b.boardToCamera.t.x(), b.boardToCamera.t.y(),
                        b.boardToCamera.t.z(), b.reprojectionErrorPx);
        }
        return found;
    }

    /// The JSON line with "boards":[{"name","markers","R","t","err"}] added
    /// (R/t/err only for a board seen in this frame).
    std::string withBoards(const std::string& line, std::span<const track::BoardPose> poses) const {
        auto rounded = [](double v, double scale) { return std::round(v * scale) / scale; };
        nlohmann::ordered_json json = nlohmann::ordered_json::parse(line);
        nlohmann::ordered_json boards = nlohmann::ordered_json::array();
        for (const track::BoardPose& b : poses) {
            nlohmann::ordered_json entry;
            entry["name"] = config_.boards[static_cast<std::size_t>(b.board)].name;
            entry["markers"] = b.markersUsed;
            if (b.valid) {
                nlohmann::ordered_json R = nlohmann::ordered_json::array();
                for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 3; ++j) R.push_back(rounded(b.boardToCamera.R(i, j), 1e7));
                entry["R"] = R;
                entry["t"] = {rounded(b.boardToCamera.t.x(), 1e7),
                              rounded(b.boardToCamera.t.y(), 1e7),
                              rounded(b.boardToCamera.t.z(), 1e7)};
                entry["err"] = rounded(b.reprojectionErrorPx, 1e4);
            }
            boards.push_back(std::move(entry));
        }
        json["boards"] = boards;
        return json.dump();
    }

    track::TrackerConfig config_;
    std::optional<CameraModel> calibration_;
    bool json_;
    std::optional<std::filesystem::path> annotateTo_;
    std::unique_ptr<track::Tracker> tracker_;
    FrameLuma luma_;
    int width_ = 0, height_ = 0;
};

}  // namespace

int commandTrack(int argc, char** argv) {
    ArgParser args(
        "marq track",
        "Detects markers in each image or video frame. With --json, prints one JSON\n"
        "object per line: "
        "{\"image\",\"frame\",\"width\",\"height\",\"ms\",\"markers\":[{\"family\",\n"
        "\"id\",\"corners\",\"R\",\"t\",\"err\"}]}; corners have pixel centres at integer\n"
        "coordinates; R/t (marker in camera frame, metres) need --calib and --size.\n"
        "With --board, the line also has \"boards\":[{\"name\",\"markers\",\"R\",\"t\",\"err\"}]\n"
        "(board in camera frame; R/t/err when the board is seen).");
    args.positional("IMAGE.pgm|IMAGE.png|IMAGE.jpg|VIDEO.y4m|VIDEO.raw",
                    "inputs, processed in order", true, true);
    args.flag("json", "print JSON lines instead of text").shortName('j');
    args.option("calib", "FILE", "camera calibration (OpenCV or ROS YAML)");
    args.numberOption("size", "METRES", "marker edge (black square) for poses");
    args.option("family", "NAME", "marker family (default tag36h11)");
    args.option("templates", "A.patt,B.patt,...",
                "ARToolKit template markers: pattern files, ids 0, 1, ... in this order (as "
                "marq synth --templates draws them); adds the template family");
    args.integerOption("max-bit-errors", "N", "bits the decoder may correct, 0..3 (default 2)");
    args.numberOption("decimate", "F", "quad search on an image decimated by F (default 1)");
    args.integerOption("threads", "N", "tracker threads (default 1)");
    args.option("board", "FILE",
                "multi-marker board (.yaml board file, or ARToolKit .cfg), posed from all its "
                "markers");
    args.numberOption("board-unit", "METRES",
                      "metres per ARToolKit board-file unit (default 0.001; YAML files are in mm)");
    args.flag("filter", "One Euro smoothing of the poses (defaults of docs/config.md)");
    args.option("annotate", "OUT.png",
                "write the image with the detections drawn (outline, corner 0 in magenta, id); "
                "needs one image input");
    if (!args.parse(argc, argv)) return kExitOk;

    track::TrackerConfig config;
    if (const auto family = args.value("family")) config.families = {track::parseFamily(*family)};
    config.templateFiles = args.list("templates", "a .patt file");
    if (!config.templateFiles.empty() &&
        std::find(config.families.begin(), config.families.end(), track::MarkerFamily::Template) ==
            config.families.end())
        config.families.push_back(track::MarkerFamily::Template);
    if (args.has("size")) config.markerSizeM = args.number("size", 0);
    config.maxBitErrors = static_cast<int>(args.integer("max-bit-errors", config.maxBitErrors));
    config.decimate = static_cast<float>(args.number("decimate", config.decimate));
    config.threads = static_cast<int>(args.integer("threads", config.threads));
    if (const auto board = args.value("board"))
        config.boards = {track::loadMarkerBoard(*board, args.number("board-unit", 0.001))};
    config.poseFilter.enabled = args.has("filter");
    std::optional<CameraModel> calibration;
    if (const auto calib = args.value("calib")) calibration = loadCalibration(*calib);
    if (!config.boards.empty() && !calibration) throw args.usageError("--board needs --calib");
    if (calibration) config.camera = *calibration;
    std::optional<std::filesystem::path> annotateTo;
    if (const auto annotate = args.value("annotate")) {
        const auto& inputs = args.positionals();
        if (inputs.size() != 1 || !capture::StillImage::formatOf(inputs.front()))
            throw args.usageError("--annotate needs exactly one image input (.pgm, .png or .jpg)");
        annotateTo = *annotate;
    }
    track::createTracker(config);  // validate options before the first input

    TrackCommand command(config, calibration, args.has("json"), annotateTo);
    for (const std::string& input : args.positionals()) command.run(input);
    std::fflush(stdout);
    return 0;
}

}  // namespace marq::app
