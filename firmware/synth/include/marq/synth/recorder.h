#pragma once
/// \file
/// `marq synth`: renders a video of a marker board (tag36h11 and template
/// markers) seen by a moving camera and writes the ground truth beside it.
///
/// For OUT.y4m it writes OUT.json (per frame: ids, image corners, marker
/// poses, visibility; the camera) and OUT.calib.yaml (the intrinsics, in
/// OpenCV's calibration format). All three appear atomically (written under a
/// temporary name, then renamed) so an interrupted run leaves no half file.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "marq/base/camera_model.h"
#include "marq/synth/board.h"

namespace marq::synth {

struct SynthOptions {
    int width = 640;
    int height = 480;
    int frames = 150;
    int fpsNumerator = 30;
    int fpsDenominator = 1;
    bool mono = false;  ///< Cmono instead of 4:2:0
    int supersampling = 4;
    double markerSizeM = 0.08;
    double focalScale = 0.9;  ///< fx = fy = focalScale * width
    std::uint64_t seed = 1;
    Effects effects;
    bool stampFrameNumber = false;  ///< draw the frame number (frame_stamp.h) top left
    /// The board (mixedBoardLayout): tag36h11 markers, then classic ARToolKit
    /// template markers from these .patt files, ids 0.. in this order (a
    /// tracker given the same list as TrackerConfig::templateFiles, the
    /// config's `tracker.templates`, reports the same ids).
    std::vector<int> tagIds{0, 7, 42, 123};
    std::vector<std::string> templateFiles;
};

struct SynthOutputs {
    std::filesystem::path video;
    std::filesystem::path groundTruth;
    std::filesystem::path calibration;
};

/// The paths the recorder writes for `video`.
SynthOutputs synthOutputsFor(const std::filesystem::path& video);

/// The intrinsics used for a recording with these options.
CameraModel synthCamera(const SynthOptions& options);

/// Throws marq::Error on invalid options or I/O failure. `progress` (may be
/// empty) is called after each frame with (framesDone, framesTotal).
SynthOutputs recordSynthetic(const SynthOptions& options, const std::filesystem::path& video,
                             const std::function<void(int, int)>& progress);

}  // namespace marq::synth
