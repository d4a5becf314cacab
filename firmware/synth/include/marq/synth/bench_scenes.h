#pragma once
/// \file
/// The image sets `marq bench track` measures trackers on: one picture per
/// (condition, size, index), deterministic, with the true corners of every
/// marker. Rendered in memory; nothing is written to disk.

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "marq/base/camera_model.h"
#include "marq/base/geometry.h"

namespace marq::synth {

enum class BenchCondition {
    Clean,
    MotionBlur,          ///< 10-20 px linear blur
    Noise,               ///< Gaussian, sigma 6 grey levels
    LowLight,            ///< mean luminance 20-40, sensor noise
    GradientVignetting,  ///< light falling 60 % across the picture, 50 % vignetting
    Occlusion,           ///< a disc covering part of one marker's border
    Tiny,                ///< black squares of 12-20 px
    SteepTilt,           ///< board tilted 55-70 degrees from the view axis
    ManyMarkers,         ///< 1-12 markers
    Clutter              ///< rectangles, lines and checkers around the paper
};

std::string_view benchConditionName(BenchCondition condition);
const std::vector<BenchCondition>& allBenchConditions();

struct BenchMarker {
    int id = 0;
    std::array<Vec2, 4> corners{};  ///< marq's order and pixel convention
    /// The marker and its quiet zone are in the picture and face the camera:
    /// a tracker should find it.
    bool expected = false;
    bool occluded = false;
};

struct BenchPicture {
    int width = 0, height = 0;
    std::vector<std::uint8_t> luma;  ///< width x height, stride = width
    std::vector<BenchMarker> markers;
    CameraModel camera;
    double markerSizeM = 0;
};

/// Renders picture `index` of a set (tag36h11, 4x supersampled).
BenchPicture renderBenchPicture(BenchCondition condition, int width, int height, int index);

}  // namespace marq::synth
