#include "marq/synth/recorder.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "marq/base/calibration.h"
#include "marq/base/error.h"
#include "marq/capture/y4m_writer.h"
#include "marq/synth/camera_path.h"
#include "marq/synth/frame_stamp.h"

namespace marq::synth {
namespace {

using Json = nlohmann::ordered_json;

double round6(double v) { return std::round(v * 1e6) / 1e6; }
double round9(double v) { return std::round(v * 1e9) / 1e9; }

Json poseJson(const Pose& pose) {
    Json r = Json::array();
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r.push_back(round9(pose.R(i, j)));
    return Json{{"R", r}, {"t", {round9(pose.t.x()), round9(pose.t.y()), round9(pose.t.z())}}};
}

void validate(const SynthOptions& o) {
    auto fail = [](const std::string& what) { throw Error("marq synth: " + what); };
    if (o.width < 64 || o.height < 64 || o.width > 8192 || o.height > 8192)
        fail("image size must be between 64x64 and 8192x8192, got " + std::to_string(o.width) +
             "x" + std::to_string(o.height));
    if (o.frames < 1) fail("--frames must be at least 1");
    if (o.fpsNumerator <= 0 || o.fpsDenominator <= 0) fail("--fps must be positive");
    if (o.supersampling < 1 || o.supersampling > 16) fail("--supersampling must be 1..16");
    if (!(o.markerSizeM > 0)) fail("--marker-size must be positive (metres)");
    if (!(o.focalScale > 0.1 && o.focalScale < 10)) fail("--focal must be within 0.1..10");
    if (o.effects.noiseSigma < 0) fail("--noise must not be negative");
    if (o.effects.blurSigma < 0 || o.effects.blurSigma > 20) fail("--blur must be within 0..20");
    if (!(o.effects.lightGain > 0 && o.effects.lightGain <= 1))
        fail("--low-light must be within (0, 1] (the brightness gain)");
    if (o.effects.vignetting < 0 || o.effects.vignetting >= 1)
        fail("--vignetting must be within [0, 1)");
}

void writeFileAtomically(const std::filesystem::path& path, const std::string& content) {
    const std::filesystem::path tmp = path.string() + ".partial";
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw Error::fromErrno("cannot create " + tmp.string(), errno);
    std::size_t done = 0;
    while (done < content.size()) {
        const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            const int err = errno;
            ::close(fd);
            throw Error::fromErrno("cannot write " + tmp.string(), err);
        }
        done += static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0 || ::close(fd) != 0)
        throw Error::fromErrno("cannot write " + tmp.string(), errno);
    std::filesystem::rename(tmp, path);
}

}  // namespace

SynthOutputs synthOutputsFor(const std::filesystem::path& video) {
    std::filesystem::path stem = video;
    stem.replace_extension();
    return {video, stem.string() + ".json", stem.string() + ".calib.yaml"};
}

CameraModel synthCamera(const SynthOptions& options) {
    CameraModel camera;
    camera.width = options.width;
    camera.height = options.height;
    camera.fx = camera.fy = options.focalScale * options.width;
    camera.cx = (options.width - 1) / 2.0;
    camera.cy = (options.height - 1) / 2.0;
    return camera;
}

SynthOutputs recordSynthetic(const SynthOptions& options, const std::filesystem::path& video,
                             const std::function<void(int, int)>& progress) {
    validate(options);
    SynthOutputs outputs = synthOutputsFor(video);
    if (video.extension() != ".y4m")
        throw Error("marq synth: --out must end in .y4m: " + video.string());
    if (video.has_parent_path()) std::filesystem::create_directories(video.parent_path());

    const CameraModel camera = synthCamera(options);
    const BoardLayout layout =
        mixedBoardLayout(options.markerSizeM, options.tagIds, options.templateFiles);
    const BoardTexture texture(layout);

    const auto format = options.mono ? capture::PixelFormat::Grey : capture::PixelFormat::Yuv420;
    capture::Y4mWriter writer(video, options.width, options.height, format, options.fpsNumerator,
                              options.fpsDenominator);
    const int chromaWidth = (options.width + 1) / 2;
    const int chromaHeight = (options.height + 1) / 2;
    // The board is grey, so the chroma planes are neutral.
    const std::vector<std::uint8_t> neutralChroma(
        static_cast<std::size_t>(chromaWidth) * chromaHeight, 128);

    Json frames = Json::array();
    std::vector<float> scratch;
    std::vector<std::uint8_t> luma;
    const double outerHalf = texture.markerOuterSizeM() / 2;
    for (int f = 0; f < options.frames; ++f) {
        const Pose boardToCamera = orbitPose(static_cast<double>(f) / options.frames);
        renderBoardView(texture, camera, boardToCamera, options.supersampling, options.effects,
                        options.seed * 1'000'003ULL + static_cast<std::uint64_t>(f), scratch, luma);

        if (options.stampFrameNumber) {
            drawFrameStamp(luma.data(), options.width, options.height, options.width,
                           static_cast<std::uint32_t>(f));
        }
        capture::Frame frame;
        frame.sequence = static_cast<std::uint64_t>(f);
        frame.width = options.width;
        frame.height = options.height;
        frame.format = format;
        frame.planes[0] = {luma.data(), options.width};
        frame.planeCount = options.mono ? 1 : 3;
        if (!options.mono) {
            frame.planes[1] = {neutralChroma.data(), chromaWidth};
            frame.planes[2] = {neutralChroma.data(), chromaWidth};
        }
        writer.write(frame);

        Json markers = Json::array();
        for (const BoardMarker& marker : layout.markers) {
            const Pose markerToCamera = boardToCamera * Pose{Mat3::Identity(), marker.centre};
            Json corners = Json::array();
            bool inFront = true;
            for (const Vec3& corner : markerCornersInMarkerFrame(options.markerSizeM)) {
                const auto pixel = camera.project(markerToCamera.apply(corner));
                if (!pixel) {
                    inFront = false;
                    break;
                }
                corners.push_back({round6(pixel->x()), round6(pixel->y())});
            }
            if (!inFront) continue;
            // Detectable needs the white quiet zone around the black square in
            // the picture too, and the printed face turned towards the camera.
            bool fullyVisible = markerToCamera.R.col(2).dot(-markerToCamera.t) > 0;
            for (double sx : {-outerHalf, outerHalf}) {
                for (double sy : {-outerHalf, outerHalf}) {
                    const auto p = camera.project(markerToCamera.apply(Vec3{sx, sy, 0}));
                    fullyVisible = fullyVisible && p && p->x() >= 1 && p->y() >= 1 &&
                                   p->x() <= options.width - 2 && p->y() <= options.height - 2;
                }
            }
            Json m{{"family", marker.patternFile.empty() ? "tag36h11" : "template"},
                   {"id", marker.id},
                   {"corners", corners},
                   {"fully_visible", fullyVisible}};
            const Json pose = poseJson(markerToCamera);
            m["R"] = pose["R"];
            m["t"] = pose["t"];
            markers.push_back(std::move(m));
        }
        const std::int64_t timestampNs = static_cast<std::int64_t>(f) * 1'000'000'000LL *
                                         options.fpsDenominator / options.fpsNumerator;
        frames.push_back(Json{{"frame", f},
                              {"timestamp_ns", timestampNs},
                              {"board_to_camera", poseJson(boardToCamera)},
                              {"markers", std::move(markers)}});
        if (progress) progress(f + 1, options.frames);
    }
    writer.close();

    Json truth;
    truth["generator"] = "marq synth";
    truth["video"] = video.filename().string();
    truth["width"] = options.width;
    truth["height"] = options.height;
    truth["fps"] = {options.fpsNumerator, options.fpsDenominator};
    truth["camera"] = {{"fx", camera.fx},
                       {"fy", camera.fy},
                       {"cx", camera.cx},
                       {"cy", camera.cy},
                       {"distortion", camera.distortion}};
    truth["marker_size"] = options.markerSizeM;
    truth["effects"] = {{"noise", options.effects.noiseSigma},
                        {"blur", options.effects.blurSigma},
                        {"low_light", options.effects.lightGain},
                        {"vignetting", options.effects.vignetting}};
    truth["seed"] = options.seed;
    truth["frame_stamp"] = options.stampFrameNumber;
    truth["board"] = Json::array();
    for (const BoardMarker& marker : layout.markers) {
        Json entry{{"family", marker.patternFile.empty() ? "tag36h11" : "template"},
                   {"id", marker.id},
                   {"centre", {marker.centre.x(), marker.centre.y(), 0.0}}};
        if (!marker.patternFile.empty()) entry["pattern"] = marker.patternFile;
        truth["board"].push_back(std::move(entry));
    }
    truth["frames"] = std::move(frames);
    writeFileAtomically(outputs.groundTruth, truth.dump(1) + "\n");
    saveOpenCvCalibration(outputs.calibration, camera);
    return outputs;
}

}  // namespace marq::synth
